//! The render scale: how the viewer follows the hand on a slow device.
//!
//! While the user drags the camera or the light, scrolls or moves a panel widget, a frame may
//! be a *preview*: the crystal drawn into the top-left corner of the attachments at a fraction
//! of the view's size, with the tessellation capped at [`PREVIEW_TESSELLATION`] (a gem's
//! paths at [`PREVIEW_GEM_BOUNCES`] meetings, without dispersion: [`preview_params`]), then
//! blitted
//! (linear filter) over the view. The fraction is chosen frame by frame from the measured
//! frame time against [`TARGET_FRAME_MS`]: the crystal's cost grows with its pixels, so the
//! next scale is the last one times the square root of target over measured, limited per
//! frame and to [`MIN_SCALE`]..1. When the interaction stops (no input for [`SETTLE`]), one
//! full-quality frame follows: the same as `render` of that view. A device fast enough draws
//! full-quality frames throughout: the first interactive frame is a full one, and previews
//! start only where it took longer than the target (and stop again once a full-scale preview
//! takes less than half of it).
//!
//! A full frame still running on the device when an interaction starts has cost at least the
//! time since it was submitted ([`RenderScale::full_frame_running`]): a gem's full frame of
//! seconds makes the first interactive frame a preview without waiting for its timestamps.
//!
//! Frame times are the intervals between the starts of consecutive interactive frames (with
//! two frames in flight that is the device's throughput); an interval longer than
//! [`MAX_INTERVAL`] is a pause in the input, not a frame time, and is not counted.

use crate::core::options::Geometry;
use crate::core::params::{CrystalParams, Optics};
use std::time::{Duration, Instant};

/// The frame time the scale aims at while the user interacts: a little under 33 ms, so that
/// the frame rate stays at 30 frames/s or more through the frame-to-frame spread.
pub const TARGET_FRAME_MS: f64 = 28.0;
/// The smallest fraction of the view's width and height a preview is drawn at.
pub const MIN_SCALE: f32 = 0.1;
/// The highest tessellation level of a preview frame (the crystal's own level if lower).
pub const PREVIEW_TESSELLATION: u32 = 8;
/// The most surface meetings a gem's preview follows (its view ray's reflection and one
/// refraction; the crystal's own `bounces` if lower): a gem's cost grows with them.
pub const PREVIEW_GEM_BOUNCES: u32 = 0;
/// How long an interaction lasts after its last input (scroll steps come apart; a drag's
/// motion events pause): the full-quality frame follows then.
pub const SETTLE: Duration = Duration::from_millis(150);
/// Intervals between interactive frames longer than this are pauses, not frame times.
const MAX_INTERVAL: Duration = Duration::from_millis(500);

/// What the next frame is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrameQuality {
    /// The full picture: full size, the crystal's own tessellation.
    Full,
    /// A preview at this fraction of the view's width and height.
    Preview(f32),
}

/// The render-scale controller.
#[derive(Debug)]
pub struct RenderScale {
    /// The scale of the next preview.
    scale: f32,
    /// Whether full-quality frames keep up while interacting (measured; assumed at first).
    full_keeps_up: bool,
    /// The last input of an interaction.
    last_input: Option<Instant>,
    /// A drag is under way (a button held on the view, or a panel widget in use).
    held: bool,
    /// The last frame drawn: when it started and what it was.
    last_frame: Option<(Instant, FrameQuality, bool)>,
    /// The last measured interactive frame time, in milliseconds.
    frame_ms: Option<f64>,
    /// The device time of the last full-quality frame (timestamps), in milliseconds.
    full_device_ms: Option<f64>,
}

impl Default for RenderScale {
    fn default() -> Self {
        Self {
            scale: 0.5,
            full_keeps_up: true,
            last_input: None,
            held: false,
            last_frame: None,
            frame_ms: None,
            full_device_ms: None,
        }
    }
}

impl RenderScale {
    /// An input that moves the picture: a drag's motion, a scroll step, a widget's new value.
    pub fn input(&mut self, now: Instant) {
        self.last_input = Some(now);
    }

    /// Whether a drag is under way.
    pub fn set_held(&mut self, held: bool) {
        self.held = held;
    }

    /// Whether the user is interacting at `now`: a drag held (from the button's press, before
    /// the first motion) or an input within [`SETTLE`].
    pub fn interacting(&self, now: Instant) -> bool {
        self.held
            || self
                .last_input
                .is_some_and(|t| now.duration_since(t) < SETTLE)
    }

    /// When the full-quality frame after an interaction is due, if the last frame was a
    /// preview (None otherwise).
    pub fn refine_at(&self, now: Instant) -> Option<Instant> {
        match self.last_frame {
            Some((_, FrameQuality::Preview(_), _)) if !self.held => {
                Some(self.last_input.map_or(now, |t| (t + SETTLE).max(now)))
            }
            _ => None,
        }
    }

    /// What to draw at `now`, and records that a frame of that quality starts: the interval
    /// since the last interactive frame updates the scale.
    pub fn begin_frame(&mut self, now: Instant) -> FrameQuality {
        let interacting = self.interacting(now);
        let was_interacting = self.last_frame.is_some_and(|(_, _, was)| was);
        if let Some((at, quality, true)) = self.last_frame {
            let interval = now.duration_since(at);
            if interacting && interval <= MAX_INTERVAL {
                self.measured(quality, interval.as_secs_f64() * 1e3);
            }
        }
        if interacting && !was_interacting {
            // An interaction starts: the full frames drawn at rest say whether they keep up.
            if let Some(ms) = self.full_device_ms {
                self.full_keeps_up = ms <= TARGET_FRAME_MS;
                if !self.full_keeps_up && self.frame_ms.is_none() {
                    self.scale = first_guess(ms);
                }
            }
        }
        let quality = if !interacting || self.full_keeps_up {
            FrameQuality::Full
        } else {
            FrameQuality::Preview(self.scale)
        };
        self.last_frame = Some((now, quality, interacting));
        quality
    }

    /// The frame just begun is drawn at full quality after all (a screenshot needs it).
    pub fn override_full(&mut self) {
        if let Some((_, quality, _)) = &mut self.last_frame {
            *quality = FrameQuality::Full;
        }
    }

    fn measured(&mut self, quality: FrameQuality, ms: f64) {
        self.frame_ms = Some(ms);
        match quality {
            FrameQuality::Full => {
                if ms > TARGET_FRAME_MS {
                    self.full_keeps_up = false;
                    self.scale = first_guess(ms);
                }
            }
            FrameQuality::Preview(scale) => {
                // Cost ~ pixels ~ scale²; a step of at most x0.6 .. x1.25 a frame.
                let factor = (TARGET_FRAME_MS / ms).sqrt().clamp(0.6, 1.25) as f32;
                let next = (scale * factor).clamp(MIN_SCALE, 1.0);
                // In steps of 1/40, so that a steady frame time keeps a steady size.
                self.scale = ((next * 40.0).round() / 40.0).clamp(MIN_SCALE, 1.0);
                if scale >= 1.0 && ms < 0.5 * TARGET_FRAME_MS {
                    self.full_keeps_up = true;
                }
            }
        }
    }

    /// A full-quality frame has been running on the device for `ms` and is not done: it costs
    /// at least that.
    pub fn full_frame_running(&mut self, ms: f64) {
        self.full_device_ms = Some(self.full_device_ms.map_or(ms, |known| known.max(ms)));
    }

    /// A submitted frame's device time (its timestamps), once it is done.
    pub fn device_time(&mut self, quality: FrameQuality, ms: f64) {
        if quality == FrameQuality::Full {
            self.full_device_ms = Some(ms);
        }
    }

    /// The panel's line: the last frame's quality and the last interactive frame time.
    pub fn describe(&self) -> String {
        let quality = match self.last_frame {
            Some((_, FrameQuality::Preview(s), _)) => format!(
                "render scale {s:.2} (tessellation \u{2264} {PREVIEW_TESSELLATION}) while moving"
            ),
            _ => "render scale 1.00 (full quality)".to_string(),
        };
        let full = self.full_device_ms.map_or(String::new(), |ms| {
            format!(", full frame {ms:.0} ms on the device")
        });
        match self.frame_ms {
            Some(ms) => format!(
                "{quality}\ninteractive frame {ms:.0} ms (target {TARGET_FRAME_MS:.0}){full}"
            ),
            None => format!("{quality}{}", full.replacen(", ", "\n", 1)),
        }
    }
}

/// What a preview frame draws of `params`: the tessellation capped at
/// [`PREVIEW_TESSELLATION`] (on the tessellated path: the mesh path keeps its own meshes), a
/// gem's paths at [`PREVIEW_GEM_BOUNCES`] meetings and one channel (no dispersion). The shape is
/// the crystal's own, so the ray tree is the full frame's.
pub fn preview_params(params: &mut CrystalParams, geometry: Geometry) {
    if geometry == Geometry::Tessellated {
        params.tessellation = params.tessellation.min(PREVIEW_TESSELLATION);
    }
    if params.optics == Optics::Gem {
        if params.bounces > PREVIEW_GEM_BOUNCES {
            params.bounces = PREVIEW_GEM_BOUNCES;
        }
        params.dispersion = 0.0;
    }
}

/// The first preview scale after full frames of `ms`: previews also cap the tessellation, so
/// they cost less than this says, and the scale then grows.
fn first_guess(ms: f64) -> f32 {
    ((TARGET_FRAME_MS / ms).sqrt() as f32).clamp(MIN_SCALE, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    #[test]
    fn a_slow_device_previews_and_converges_on_the_target() {
        let mut s = RenderScale::default();
        let t0 = Instant::now();
        // Frames cost 5 ms + 200 ms x scale² (full: 250 ms).
        let cost = |q: FrameQuality| match q {
            FrameQuality::Full => 250,
            FrameQuality::Preview(s) => 5 + (200.0 * s * s) as u64,
        };
        let mut now = t0;
        s.set_held(true);
        let mut last = FrameQuality::Full;
        for _ in 0..40 {
            s.input(now);
            last = s.begin_frame(now);
            now += ms(cost(last));
        }
        let FrameQuality::Preview(scale) = last else {
            panic!("a slow device previews: {last:?}")
        };
        let t = cost(last) as f64;
        assert!((25.0..=40.0).contains(&t), "{scale}: {t} ms");
        // Released: previews until SETTLE has passed, then the full picture.
        s.set_held(false);
        let refine = s.refine_at(now).expect("a refine is due");
        assert!(refine <= now + SETTLE);
        assert_eq!(s.begin_frame(refine + ms(1)), FrameQuality::Full);
        assert_eq!(s.refine_at(refine + ms(2)), None);
    }

    #[test]
    fn a_fast_device_stays_at_full_quality() {
        let mut s = RenderScale::default();
        let mut now = Instant::now();
        s.set_held(true);
        for _ in 0..20 {
            s.input(now);
            assert_eq!(s.begin_frame(now), FrameQuality::Full);
            now += ms(10);
        }
        assert_eq!(s.refine_at(now), None);
    }

    #[test]
    fn at_rest_every_frame_is_full() {
        let mut s = RenderScale::default();
        let now = Instant::now();
        assert!(!s.interacting(now));
        assert_eq!(s.begin_frame(now), FrameQuality::Full);
    }

    #[test]
    fn a_full_frame_still_running_makes_the_first_interactive_frame_a_preview() {
        let mut s = RenderScale::default();
        let now = Instant::now();
        // At rest, one full frame (a gem's, seconds long) submitted and not done.
        assert_eq!(s.begin_frame(now), FrameQuality::Full);
        let later = now + ms(600);
        s.full_frame_running(600.0);
        s.set_held(true);
        s.input(later);
        // At the scale a 600 ms frame suggests: sqrt(28 / 600).
        let first = s.begin_frame(later);
        assert!(
            matches!(first, FrameQuality::Preview(scale) if (scale - 0.216).abs() < 0.001),
            "{first:?}"
        );
        // Without it the first interactive frame is a full one.
        let mut t = RenderScale::default();
        assert_eq!(t.begin_frame(now), FrameQuality::Full);
        t.set_held(true);
        t.input(later);
        assert_eq!(t.begin_frame(later), FrameQuality::Full);
    }

    #[test]
    fn a_gems_preview_follows_fewer_paths_and_one_channel() {
        let mut gem = CrystalParams {
            optics: Optics::Gem,
            bounces: 6,
            dispersion: 55.0,
            tessellation: 48,
            ..Default::default()
        };
        preview_params(&mut gem, Geometry::Tessellated);
        assert_eq!(
            (gem.bounces, gem.dispersion, gem.tessellation),
            (PREVIEW_GEM_BOUNCES, 0.0, PREVIEW_TESSELLATION)
        );
        let mut report = CrystalParams {
            tessellation: 48,
            ..Default::default()
        };
        let before = report.clone();
        preview_params(&mut report, Geometry::Mesh);
        assert_eq!(format!("{report:?}"), format!("{before:?}"));
    }
}
