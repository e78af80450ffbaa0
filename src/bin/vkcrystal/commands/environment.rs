//! `vkcrystal environment`: the built-in `studio` environment written out as an image file.

use crate::cli::EnvironmentArgs;
use crate::stdout::say;
use vkcrystal::core::environment::Environment;
use vkcrystal::host::output;
use vkcrystal::Error;

/// Runs the subcommand: checks the file name and the width, then writes the map atomically
/// and prints its path.
pub fn run(args: EnvironmentArgs) -> Result<(), Error> {
    let EnvironmentArgs {
        output: path,
        width,
    } = args;
    // `-o -`: Radiance HDR on standard output, unless that is a terminal.
    let to_stdout = crate::stdout::is_dash(&path, "studio.hdr")?;
    let extension = match to_stdout {
        true => "hdr".to_string(),
        false => output::extension_of(&path),
    };
    if !matches!(extension.as_str(), "hdr" | "exr") {
        return Err(Error::Input(format!(
            "-o {}: an environment is written as .hdr (Radiance) or .exr (OpenEXR)",
            path.display()
        )));
    }
    if width % 2 != 0 {
        return Err(Error::Input(format!(
            "--width {width}: an equirectangular map is twice as wide as it is high: give an \
             even width"
        )));
    }
    let path = match to_stdout {
        true => path,
        false => output::check_output_path(&path)?,
    };
    let studio = Environment::studio(width);
    let (w, h) = (studio.width(), studio.height());
    let mut bytes = std::io::Cursor::new(Vec::new());
    let encoded = if extension == "hdr" {
        let pixels: Vec<image::Rgb<f32>> = studio.texels().iter().map(|t| image::Rgb(*t)).collect();
        image::codecs::hdr::HdrEncoder::new(&mut bytes).encode(&pixels, w as usize, h as usize)
    } else {
        let floats: Vec<f32> = studio.texels().iter().flatten().copied().collect();
        image::ImageEncoder::write_image(
            image::codecs::openexr::OpenExrEncoder::new(&mut bytes),
            bytemuck::cast_slice(&floats),
            w,
            h,
            image::ExtendedColorType::Rgb32F,
        )
    };
    encoded.map_err(|e| Error::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(e.to_string()),
    })?;
    if to_stdout {
        return crate::stdout::write(bytes.get_ref());
    }
    output::write_bytes_atomic(&path, bytes.get_ref())?;
    say!("{}", path.display())
}
