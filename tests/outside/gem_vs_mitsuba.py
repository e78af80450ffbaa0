"""The gem optics against an independent path tracer: Mitsuba 3 rendering the exported mesh as a
smooth dielectric in the same environment, from the same camera.

vkcrystal renders the gem on the GPU (`vkcrystal render`, optics = gem); the same crystal is
exported as a mesh (`vkcrystal export`, PLY) and Mitsuba 3 (scalar_rgb, its `path` integrator,
a `dielectric` BSDF, an `envmap` emitter) path traces it. They share nothing but the mesh's
source (the properties), the environment file and the camera. The highlight of the directional
light is off (specular_strength = 0: Mitsuba has no such light), and so is dispersion (Mitsuba's
rgb variant has one index of refraction). Absorption is off but in the absorbing case, where
Mitsuba's `volpath` integrator meets a homogeneous absorbing medium inside the mesh.

Not part of `cargo test` (it needs Mitsuba from PyPI and minutes of CPU). Run by hand:

    pip install mitsuba flip-evaluator
    cargo build --release --features shader-compiler
    python3 tests/outside/gem_vs_mitsuba.py --vkcrystal target/release/vkcrystal --out /tmp/gems

It prints, per case, the mean FLIP (LDR, both images through the same sRGB encoding) and writes
ours, Mitsuba's and the FLIP map side by side as PNGs.
"""

import argparse
import math
import os
import subprocess
import sys
import tomllib

import numpy as np

import mitsuba as mi

mi.set_variant("scalar_rgb")

import flip_evaluator as flip  # noqa: E402  (after the variant)

# The camera both use: vkcrystal's orbit camera, looking at the origin with +Y up.
CAMERA = {"camera_distance": 3.4, "camera_yaw": 25.0, "camera_pitch": 18.0, "fov": 40.0}

# Cases: (name, preset, extra properties).
CASES = [
    ("ball, glass (displacement 0: a convex sphere)", "glass",
     {"absorption_color": "#ffffff", "displacement": 0.0}),
    ("ball, diamond", "diamond", {"dispersion": "off", "displacement": 0.0}),
    ("shallow, glass (displacement 0.1)", "glass",
     {"absorption_color": "#ffffff", "displacement": 0.1}),
    ("medium, glass (displacement 0.25)", "glass",
     {"absorption_color": "#ffffff", "displacement": 0.25}),
    ("glass", "glass", {"absorption_color": "#ffffff"}),
    ("diamond", "diamond", {"dispersion": "off"}),
    ("quartz", "quartz", {"dispersion": "off"}),
    ("ruby's shape (no absorption)", "ruby",
     {"dispersion": "off", "absorption_color": "#ffffff"}),
    ("glass, ior 1 (the environment alone)", "glass", {"absorption_color": "#ffffff", "ior": 1.0}),
    # The ruby's own absorption (its preset's colour over its distance): Mitsuba's `volpath`
    # with a homogeneous, purely absorbing medium inside the mesh.
    ("ruby, absorbing", "ruby", {"dispersion": "off"}),
    ("ball, ruby absorbing", "ruby", {"dispersion": "off", "displacement": 0.0}),
]

# The absorbing cases: Mitsuba gets the preset's absorption as a medium inside the mesh.
ABSORBING = {"ruby, absorbing", "ball, ruby absorbing"}

PRESETS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "presets")


def gem_property(preset, extra, key, default=None):
    """The value of property `key` for a case: its own override, else the preset file's."""
    if key in extra:
        return extra[key]
    with open(os.path.join(PRESETS, f"{preset}.toml"), "rb") as f:
        return tomllib.load(f).get(key, default)


# Mitsuba's normals: the mesh's vertex normals (the exact surface's, interpolated across each
# triangle) or each triangle's own (flat facets, as vkcrystal's exact surface is): --face-normals.
FACE_NORMALS = False


def srgb_hex_to_linear(text):
    c = np.array([int(text[i:i + 2], 16) / 255.0 for i in (1, 3, 5)])
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def extinction(preset, extra):
    """Beer-Lambert with vkcrystal's law, white becoming `absorption_color` (sRGB) over
    `absorption_distance`, is an extinction of -ln(colour) / distance per channel."""
    color = srgb_hex_to_linear(gem_property(preset, extra, "absorption_color", "#ffffff"))
    distance = float(gem_property(preset, extra, "absorption_distance", 1.0))
    return -np.log(np.clip(color, 1e-6, 1.0)) / distance


def render_mitsuba(name, preset, extra, mesh_path, env_path, size, spp, seed=0):
    """Mitsuba's image of case `name`. An absorbing case is rendered once a channel, each with a
    grey medium of that channel's extinction: with one RGB extinction, `volpath` samples the
    free path by one channel at random and a ruby's red light, which passes where green and blue
    die, is carried by the red third of the paths only (its image about a third as bright in
    red through the crystal, measured on the ball against the grey medium)."""
    if name not in ABSORBING:
        return np.array(mi.render(mitsuba_scene(name, preset, extra, mesh_path, env_path, size,
                                                spp, seed)))[..., :3]
    channels = []
    for c, sigma in enumerate(extinction(preset, extra)):
        scene = mitsuba_scene(name, preset, extra, mesh_path, env_path, size, spp, seed,
                              {"type": "homogeneous", "albedo": 0.0, "sigma_t": float(sigma)})
        channels.append(np.array(mi.render(scene))[..., c])
    return np.stack(channels, -1)


def studio_like(width):
    """An equirectangular environment: a dim vertical gradient and three bright soft boxes
    (vkcrystal's convention: u = 0.5 faces -Z, v = 0 is up)."""
    height = width // 2
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    phi = (u[None, :] - 0.5) * 2 * math.pi
    theta = v[:, None] * math.pi
    d = np.stack(
        [np.sin(theta) * np.sin(phi), np.cos(theta) + 0 * phi, -np.sin(theta) * np.cos(phi)], -1
    )
    up = d[..., 1]
    sky = np.where(up[..., None] > 0, 0.35 + 0.25 * up[..., None], 0.12 + 0.08 * (1 + up[..., None]))
    env = sky * np.array([0.9, 0.95, 1.05])
    boxes = [
        ((-0.55, 0.55, 0.63), 0.35, (12.0, 11.6, 11.0)),
        ((0.75, 0.35, -0.55), 0.30, (9.0, 9.5, 10.5)),
        ((0.10, 0.95, 0.25), 0.25, (6.0, 6.0, 6.0)),
    ]
    for direction, size, radiance in boxes:
        c = np.array(direction) / np.linalg.norm(direction)
        cosang = (d * c).sum(-1)
        inside = np.clip((cosang - math.cos(size)) / (1 - math.cos(size)) * 4, 0, 1)
        env = env + inside[..., None] * np.array(radiance)
    return env.astype(np.float32)


def to_srgb8(linear):
    a = np.clip(linear, 0, None)
    # Both images go through the same clamp and sRGB encoding.
    s = np.where(a <= 0.0031308, 12.92 * a, 1.055 * np.power(np.clip(a, 0.0031308, None), 1 / 2.4) - 0.055)
    return np.clip(s, 0, 1)


def camera_position():
    yaw, pitch = math.radians(CAMERA["camera_yaw"]), math.radians(CAMERA["camera_pitch"])
    r = CAMERA["camera_distance"]
    return [r * math.cos(pitch) * math.sin(yaw), r * math.sin(pitch), r * math.cos(pitch) * math.cos(yaw)]


def run(cmd):
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: {done.stderr}")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--vkcrystal", default="target/release/vkcrystal")
    p.add_argument("--out", default="/tmp/gem-vs-mitsuba")
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--spp", type=int, default=512)
    p.add_argument("--detail", type=int, default=128)
    p.add_argument("--only", help="run the cases whose name starts with this")
    p.add_argument("--bounces", type=int, default=32,
                   help="vkcrystal's surface meetings per branch of the tree of paths")
    p.add_argument("--supersample", type=int, default=2,
                   help="vkcrystal's shading samples per pixel along each axis")
    p.add_argument("--face-normals", action="store_true",
                   help="Mitsuba shades each triangle with its own normal, not the vertex normals")
    p.add_argument("--reuse", action="store_true",
                   help="reuse Mitsuba's images (and meshes) from an earlier run into --out")
    args = p.parse_args()
    global FACE_NORMALS
    FACE_NORMALS = args.face_normals
    os.makedirs(args.out, exist_ok=True)
    env_path = os.path.join(args.out, "environment.exr")
    env = studio_like(1024)
    mi.Bitmap(env).write(env_path)

    for name, preset, extra in CASES:
        if args.only and not name.startswith(args.only):
            continue
        props = dict(CAMERA)
        props.update(extra)
        props.update({"environment": env_path, "specular_strength": 0.0,
                      "bounces": args.bounces})
        sets = []
        for k, v in props.items():
            sets += ["--set", f"{k}={v}"]
        slug = "-".join(w for w in name.replace(",", "").split()[:2])
        ours_path = os.path.join(args.out, f"{slug}-vkcrystal.exr")
        run([args.vkcrystal, "render", "--preset", preset, *sets, "--width", str(args.size),
             "--height", str(args.size), "--supersample", str(args.supersample), "-o", ours_path])
        mesh_path = os.path.join(args.out, f"{slug}.ply")
        theirs_path = os.path.join(args.out, f"{slug}-mitsuba.exr")
        if args.reuse and os.path.exists(theirs_path):
            compare(name, slug, np.array(mi.Bitmap(theirs_path))[..., :3], ours_path, args)
            continue
        shape_sets = []
        for k, v in extra.items():
            shape_sets += ["--set", f"{k}={v}"]
        run([args.vkcrystal, "export", "--preset", preset, *shape_sets, "--detail", str(args.detail),
             "-o", mesh_path])
        theirs = render_mitsuba(name, preset, extra, mesh_path, env_path, args.size, args.spp)
        mi.Bitmap(theirs.astype(np.float32)).write(theirs_path)
        compare(name, slug, theirs, ours_path, args)


def mitsuba_scene(name, preset, extra, mesh_path, env_path, size, spp, seed=0, interior=None):
    """Mitsuba's scene for case `name`: the exported mesh as a smooth dielectric (with the
    `interior` medium inside, traced by `volpath`) in the environment, from the shared camera."""
    ior = float(gem_property(preset, extra, "ior"))
    gem = {"type": "ply", "filename": mesh_path, "face_normals": FACE_NORMALS,
           "bsdf": {"type": "dielectric", "int_ior": max(ior, 1.0 + 1e-4), "ext_ior": 1.0}}
    integrator = "path"
    if interior is not None:
        gem["interior"] = interior
        integrator = "volpath"
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": integrator, "max_depth": 64, "rr_depth": 64},
        "sensor": {
            "type": "perspective",
            "fov": CAMERA["fov"],
            "fov_axis": "y",
            "to_world": mi.ScalarTransform4f().look_at(origin=camera_position(), target=[0, 0, 0], up=[0, 1, 0]),
            "film": {"type": "hdrfilm", "width": size, "height": size,
                     "rfilter": {"type": "box"}, "pixel_format": "rgb"},
            "sampler": {"type": "independent", "sample_count": spp, "seed": seed},
        },
        # Mitsuba's map puts u = 0 at -Z (vkcrystal's u = 0.5): half a turn about +Y.
        "environment": {"type": "envmap", "filename": env_path,
                        "to_world": mi.ScalarTransform4f().rotate([0, 1, 0], 180)},
        "gem": gem,
    })


def compare(name, slug, theirs, ours_path, args):
    """Prints the mean FLIP of ours against theirs and writes both and the map side by side."""
    ours = np.array(mi.Bitmap(ours_path))[..., :3]
    a, b = to_srgb8(theirs), to_srgb8(ours)
    error_map, mean, _ = flip.evaluate(a.astype(np.float32), b.astype(np.float32), "LDR")
    print(f"{name}: mean FLIP {mean:.4f} (vkcrystal against Mitsuba 3, {args.spp} spp)", flush=True)
    strip = np.concatenate([a, b, error_map[..., :3] if error_map.ndim == 3 else np.repeat(error_map[..., None], 3, -1)], 1)
    mi.Bitmap((strip * 255).round().astype(np.uint8)).write(os.path.join(args.out, f"{slug}.png"))


if __name__ == "__main__":
    main()
