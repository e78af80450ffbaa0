#!/usr/bin/env python3
"""How much of the distance between vkcrystal's gem and Mitsuba 3 is sampling.

Run after `gem_vs_mitsuba.py` (same --out, --size and --vkcrystal; its images, meshes and
environment are reused): renders each case again with Mitsuba at another seed, and with
vkcrystal at `--factor` times the size (then box-filtered to the size: factor x 4 shading
samples a pixel along each axis at `--supersample 4`), and prints mean FLIP of each side
against itself and of the two against each other.

    python3 tests/outside/gem_sampling.py --vkcrystal target/debug/vkcrystal --out /tmp/gems \
        --size 64 --factor 2 --only glass
"""

import argparse
import importlib.util
import os
import subprocess

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location("gem_vs_mitsuba", os.path.join(HERE, "gem_vs_mitsuba.py"))
g = importlib.util.module_from_spec(spec)
spec.loader.exec_module(g)
mi, flip = g.mi, g.flip


def mean_flip(a, b):
    return flip.evaluate(g.to_srgb8(a).astype(np.float32), g.to_srgb8(b).astype(np.float32), "LDR")[1]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--vkcrystal", default="target/release/vkcrystal")
    p.add_argument("--out", default="/tmp/gem-vs-mitsuba")
    p.add_argument("--size", type=int, default=64)
    p.add_argument("--spp", type=int, default=512, help="Mitsuba's samples a pixel at the second seed")
    p.add_argument("--seed", type=int, default=2)
    p.add_argument("--factor", type=int, default=2)
    p.add_argument("--bounces", type=int, default=32)
    p.add_argument("--only", help="the cases whose name starts with this")
    p.add_argument("--face-normals", action="store_true", help="as gem_vs_mitsuba.py's")
    args = p.parse_args()
    g.FACE_NORMALS = args.face_normals
    env_path = os.path.join(args.out, "environment.exr")
    n, k = args.size, args.factor
    for name, preset, extra in g.CASES:
        if args.only and not name.startswith(args.only):
            continue
        slug = "-".join(w for w in name.replace(",", "").split()[:2])
        props = dict(g.CAMERA)
        props.update(extra)
        props.update({"environment": env_path, "specular_strength": 0.0, "bounces": args.bounces})
        sets = [a for key, v in props.items() for a in ("--set", f"{key}={v}")]
        fine_path = os.path.join(args.out, f"{slug}-vkcrystal-x{k}.exr")
        subprocess.run([args.vkcrystal, "render", "--preset", preset, *sets, "--width", str(n * k),
                        "--height", str(n * k), "--supersample", "4", "-o", fine_path], check=True,
                       stdout=subprocess.DEVNULL)
        fine = np.array(mi.Bitmap(fine_path))[..., :3].astype(np.float64)
        fine = fine.reshape(n, k, n, k, 3).mean(axis=(1, 3))
        ours = np.array(mi.Bitmap(os.path.join(args.out, f"{slug}-vkcrystal.exr")))[..., :3]
        theirs = np.array(mi.Bitmap(os.path.join(args.out, f"{slug}-mitsuba.exr")))[..., :3]
        again = g.render_mitsuba(name, preset, extra, os.path.join(args.out, f"{slug}.ply"), env_path, n,
                                 args.spp, args.seed)
        s = 4 * k
        print(f"{name}: Mitsuba against itself (seed {args.seed}, {args.spp} spp) {mean_flip(theirs, again):.4f}; "
              f"vkcrystal 4x4 against {s}x{s} {mean_flip(ours, fine):.4f}; Mitsuba against vkcrystal "
              f"4x4 {mean_flip(theirs, ours):.4f}, {s}x{s} {mean_flip(theirs, fine):.4f}; "
              f"both Mitsuba images' mean against {s}x{s} {mean_flip((theirs + again) / 2, fine):.4f}",
              flush=True)


if __name__ == "__main__":
    main()
