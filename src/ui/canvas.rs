//! Quads for the overlay: rectangles, sprites and text laid out in pixels (origin at the top
//! left, y down), each with a multiply colour (linear RGBA, premultiplied when drawn).

use super::atlas::{Atlas, FontFace, Sprite, GLYPH_PX};

/// `OverlayQuad` in overlay.vert: 48 bytes, std430.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Quad {
    /// x0, y0, x1, y1 in pixels.
    pub rect: [f32; 4],
    /// u0, v0, u1, v1 in the atlas.
    pub uv: [f32; 4],
    /// Linear RGBA multiply colour (straight alpha).
    pub color: [f32; 4],
}

/// As many quads as one frame draws at most; more are dropped (and counted).
pub const MAX_QUADS: usize = 4096;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    Left,
    Centre,
    Right,
}

pub struct Canvas<'a> {
    pub atlas: &'a Atlas,
    pub quads: Vec<Quad>,
    pub width: f32,
    pub height: f32,
    /// The window's scale factor: sizes given in logical pixels grow with it.
    pub scale: f32,
    pub dropped: usize,
}

/// An sRGB colour (0..1 per channel) in linear terms, with alpha.
pub fn srgb(r: f32, g: f32, b: f32, a: f32) -> [f32; 4] {
    let l = |c: f32| if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) };
    [l(r), l(g), l(b), a]
}

impl<'a> Canvas<'a> {
    pub fn new(atlas: &'a Atlas, width: f32, height: f32, scale: f32) -> Canvas<'a> {
        let scale = if scale.is_finite() && scale > 0.0 { scale } else { 1.0 };
        Canvas { atlas, quads: Vec::new(), width, height, scale, dropped: 0 }
    }

    fn push(&mut self, q: Quad) {
        if !(q.rect.iter().chain(&q.color).all(|v| v.is_finite())) {
            return;
        }
        if self.quads.len() < MAX_QUADS {
            self.quads.push(q);
        } else {
            self.dropped += 1;
        }
    }

    pub fn sprite(&mut self, sprite: Sprite, x: f32, y: f32, w: f32, h: f32, color: [f32; 4]) {
        let uv = self.atlas.uv(self.atlas.sprites[&sprite]);
        self.push(Quad { rect: [x, y, x + w, y + h], uv, color });
    }

    pub fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, color: [f32; 4]) {
        self.sprite(Sprite::White, x, y, w, h, color);
    }

    /// Text width in pixels at `size` (pixel height of the face's em).
    pub fn measure(&self, face: FontFace, size: f32, text: &str) -> f32 {
        let k = size / GLYPH_PX;
        text.chars().filter_map(|c| self.atlas.glyph(face, c)).map(|g| g.advance * k).sum()
    }

    /// Draws `text` with its top at `y` (aligned at `x` by `align`); returns its width.
    #[allow(clippy::too_many_arguments)] // face and size, position and alignment, colour, text
    pub fn text(
        &mut self,
        face: FontFace,
        size: f32,
        x: f32,
        y: f32,
        align: Align,
        color: [f32; 4],
        text: &str,
    ) -> f32 {
        let w = self.measure(face, size, text);
        let k = size / GLYPH_PX;
        let mut pen = match align {
            Align::Left => x,
            Align::Centre => x - w * 0.5,
            Align::Right => x - w,
        };
        let baseline = y + self.atlas.ascent.get(&face).copied().unwrap_or(GLYPH_PX * 0.8) * k;
        for c in text.chars() {
            let Some(g) = self.atlas.glyph(face, c).copied() else { continue };
            if g.rect[2] > g.rect[0] {
                let gx = pen + g.offset[0] * k;
                let gy = baseline + g.offset[1] * k;
                let gw = (g.rect[2] - g.rect[0]) as f32 * k;
                let gh = (g.rect[3] - g.rect[1]) as f32 * k;
                let uv = self.atlas.uv(g.rect);
                self.push(Quad { rect: [gx, gy, gx + gw, gy + gh], uv, color });
            }
            pen += g.advance * k;
        }
        w
    }

    /// Text with a dark drop shadow, for legibility over the scene.
    #[allow(clippy::too_many_arguments)]
    pub fn shadowed(&mut self, face: FontFace, size: f32, x: f32, y: f32, align: Align, color: [f32; 4], text: &str) {
        let o = (size * 0.06).max(1.0);
        self.text(face, size, x + o, y + o, align, [0.0, 0.0, 0.0, color[3] * 0.8], text);
        self.text(face, size, x, y, align, color, text);
    }

    /// A bar: a dark frame, the filled part, and a brighter trail showing recent loss.
    #[allow(clippy::too_many_arguments)]
    pub fn bar(&mut self, x: f32, y: f32, w: f32, h: f32, fill: f32, trail: f32, color: [f32; 4]) {
        let f = if fill.is_finite() { fill.clamp(0.0, 1.0) } else { 0.0 };
        let t = if trail.is_finite() { trail.clamp(f, 1.0) } else { f };
        let b = (h * 0.15).max(1.0);
        self.rect(x - b, y - b, w + 2.0 * b, h + 2.0 * b, [0.0, 0.0, 0.0, 0.75]);
        self.rect(x, y, w, h, [0.02, 0.02, 0.02, 0.85]);
        if t > f {
            self.rect(x + w * f, y, w * (t - f), h, [0.9, 0.75, 0.4, 0.9]);
        }
        self.rect(x, y, w * f, h, color);
    }

    /// The whole screen in one colour (fades).
    pub fn fill(&mut self, color: [f32; 4]) {
        self.rect(0.0, 0.0, self.width, self.height, color);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_laid_out_left_to_right_and_centred_text_straddles_x() {
        let a = Atlas::build();
        let mut c = Canvas::new(&a, 800.0, 600.0, 1.0);
        let w = c.text(FontFace::Sans, 20.0, 10.0, 10.0, Align::Left, [1.0; 4], "HP 100");
        assert!(w > 40.0 && w < 100.0, "{w}");
        assert_eq!(c.quads.len(), 5, "one quad per visible glyph, none for the space");
        assert!(c.quads.windows(2).all(|q| q[1].rect[0] > q[0].rect[0]));
        let mut c = Canvas::new(&a, 800.0, 600.0, 1.0);
        c.text(FontFace::SerifBold, 40.0, 400.0, 100.0, Align::Centre, [1.0; 4], "YOU DIED");
        let (lo, hi) = c.quads.iter().fold((f32::MAX, f32::MIN), |(l, h), q| (l.min(q.rect[0]), h.max(q.rect[2])));
        assert!(lo < 400.0 && hi > 400.0 && ((400.0 - lo) - (hi - 400.0)).abs() < 12.0, "{lo} {hi}");
    }

    #[test]
    fn bars_clamp_and_bad_numbers_draw_nothing_wrong() {
        let a = Atlas::build();
        let mut c = Canvas::new(&a, 800.0, 600.0, 1.0);
        c.bar(0.0, 0.0, 100.0, 10.0, 2.0, f32::NAN, [1.0; 4]);
        let filled = c.quads.last().unwrap();
        assert_eq!(filled.rect[2], 100.0);
        c.rect(f32::NAN, 0.0, 1.0, 1.0, [1.0; 4]);
        assert!(c.quads.iter().all(|q| q.rect.iter().all(|v| v.is_finite())));
        for _ in 0..MAX_QUADS {
            c.rect(0.0, 0.0, 1.0, 1.0, [1.0; 4]);
        }
        assert_eq!(c.quads.len(), MAX_QUADS);
        assert!(c.dropped > 0);
    }
}
