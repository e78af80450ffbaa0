//! Colours: `#rrggbb` sRGB parsing, sRGB/linear conversion and packing for push constants.

use std::fmt;

/// A colour as the user wrote it: 8-bit sRGB (display-encoded) channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Srgb8 {
    /// Red.
    pub r: u8,
    /// Green.
    pub g: u8,
    /// Blue.
    pub b: u8,
}

impl Srgb8 {
    /// A colour from its channels.
    pub const fn new(r: u8, g: u8, b: u8) -> Self {
        Self { r, g, b }
    }

    /// Parses `#rrggbb` (the `#` is required).
    pub fn parse(text: &str) -> Result<Self, String> {
        let t = text.trim();
        let hex = t
            .strip_prefix('#')
            .ok_or_else(|| format!("'{t}' is not a colour: expected #rrggbb"))?;
        if hex.len() != 6 || !hex.chars().all(|c| c.is_ascii_hexdigit()) {
            return Err(format!(
                "'{t}' is not a colour: expected # and six hex digits (#rrggbb)"
            ));
        }
        let channel = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).expect("hex digits");
        Ok(Self::new(channel(0), channel(2), channel(4)))
    }

    /// Packs the sRGB bytes as GLSL `unpackUnorm4x8` reads them (r in the low byte).
    pub fn pack(self) -> u32 {
        u32::from_le_bytes([self.r, self.g, self.b, 255])
    }

    /// The colour in linear light, each channel in [0, 1].
    pub fn to_linear(self) -> [f32; 3] {
        [self.r, self.g, self.b].map(|c| srgb_to_linear(c as f32 / 255.0))
    }
}

impl fmt::Display for Srgb8 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
    }
}

/// sRGB transfer function: encoded [0, 1] to linear [0, 1].
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// sRGB transfer function: linear [0, 1] to encoded [0, 1].
pub fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// A saturated colour from a hue in [0, 1), in linear light (`hue_color` in
/// `shaders/include/color.glsl`: the cells colour mode's random cell colours).
pub fn hue_color(hue: f32, saturation: f32, value: f32) -> [f32; 3] {
    [0.0, 2.0 / 3.0, 1.0 / 3.0].map(|o: f32| {
        let h = hue + o;
        let k = ((h - h.floor()) * 6.0 - 3.0).abs() - 1.0;
        srgb_to_linear(value * (1.0 + (k.clamp(0.0, 1.0) - 1.0) * saturation))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_prints() {
        let c = Srgb8::parse("#ec340F").unwrap();
        assert_eq!(c, Srgb8::new(0xec, 0x34, 0x0f));
        assert_eq!(c.to_string(), "#ec340f");
        assert!(Srgb8::parse("ec340f").is_err());
        assert!(Srgb8::parse("#ec34").is_err());
        assert!(Srgb8::parse("#gg0000").is_err());
    }

    #[test]
    fn hue_colors_are_the_primaries_at_thirds() {
        let red = hue_color(0.0, 1.0, 1.0);
        assert_eq!(red, [1.0, 0.0, 0.0]);
        let green = hue_color(1.0 / 3.0, 1.0, 1.0);
        assert!(
            green[1] > 0.999 && green[0] < 1e-3 && green[2] < 1e-3,
            "{green:?}"
        );
        assert_eq!(hue_color(0.5, 0.0, 1.0), [1.0, 1.0, 1.0]);
    }

    #[test]
    fn transfer_round_trip() {
        for i in 0..=255 {
            let c = i as f32 / 255.0;
            assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-5);
        }
    }
}
