mod common;
#[test]
fn probe() {
    let a = image::open(std::env::var("A").unwrap()).unwrap().to_rgba8();
    let b = image::open(std::env::var("B").unwrap()).unwrap().to_rgba8();
    let (_, mean) = common::flip(&a, &b);
    println!("FLIP {mean:.4}");
}
