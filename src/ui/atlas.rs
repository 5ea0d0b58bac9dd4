//! One RGBA8 atlas for all overlay drawing: white shapes whose alpha is coverage (glyphs,
//! a solid square, a soft-edged band for banners, a vignette disc, a potion icon), tinted by
//! each quad's multiply colour.

use std::collections::BTreeMap;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};

/// Pixel height glyphs are rasterised at; quads scale them (with mips) to any size.
pub const GLYPH_PX: f32 = 56.0;
pub const WIDTH: u32 = 1024;
pub const HEIGHT: u32 = 1024;
const PAD: u32 = 2;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum FontFace {
    /// The HUD's labels and numbers.
    Sans,
    /// Titles and banners.
    SerifBold,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Sprite {
    /// A solid square: bars and panels.
    White,
    /// Transparent at the top and bottom, opaque in the middle: banners' backdrops.
    Band,
    /// A flask: the potion count's icon.
    Potion,
}

/// Where a glyph is in the atlas and how it sits on the line, in `GLYPH_PX` pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Glyph {
    /// Atlas rectangle (x0, y0, x1, y1) in texels.
    pub rect: [u32; 4],
    /// Offset of the rectangle's top left from the pen position on the baseline.
    pub offset: [f32; 2],
    pub advance: f32,
}

pub struct Atlas {
    pub rgba8: Vec<u8>,
    pub glyphs: BTreeMap<(FontFace, char), Glyph>,
    pub sprites: BTreeMap<Sprite, [u32; 4]>,
    /// Ascent of each face (pixels above the baseline at `GLYPH_PX`).
    pub ascent: BTreeMap<FontFace, f32>,
}

/// The characters the atlas holds: printable ASCII (others draw as '?').
pub fn charset() -> impl Iterator<Item = char> {
    (32u8..127).map(char::from)
}

/// A sprite made by code: which, its size in texels, and its coverage at (u, v).
type Shape = (Sprite, u32, u32, fn(f32, f32) -> f32);

struct Packer {
    x: u32,
    y: u32,
    row: u32,
}

impl Packer {
    fn place(&mut self, w: u32, h: u32) -> Option<(u32, u32)> {
        if self.x + w + PAD > WIDTH {
            self.x = PAD;
            self.y += self.row + PAD;
            self.row = 0;
        }
        if self.y + h + PAD > HEIGHT {
            return None;
        }
        let at = (self.x, self.y);
        self.x += w + PAD;
        self.row = self.row.max(h);
        Some(at)
    }
}

impl Atlas {
    pub fn build() -> Atlas {
        let mut a = Atlas {
            rgba8: vec![0; (WIDTH * HEIGHT * 4) as usize],
            glyphs: BTreeMap::new(),
            sprites: BTreeMap::new(),
            ascent: BTreeMap::new(),
        };
        let mut packer = Packer { x: PAD, y: PAD, row: 0 };
        // Sprites first: fixed sizes, drawn by formulas of (u, v) in [0, 1].
        let shapes: [Shape; 3] = [
            (Sprite::White, 8, 8, |_, _| 1.0),
            (Sprite::Band, 8, 64, |_, v| {
                let d = (v - 0.5).abs() * 2.0;
                (1.0 - d * d).clamp(0.0, 1.0).powf(0.6)
            }),
            (Sprite::Potion, 64, 64, potion),
        ];
        for (sprite, w, h, f) in shapes {
            let (x0, y0) = packer.place(w, h).expect("sprites fit the atlas");
            for y in 0..h {
                for x in 0..w {
                    let c = f((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                    a.put(x0 + x, y0 + y, c);
                }
            }
            a.sprites.insert(sprite, [x0, y0, x0 + w, y0 + h]);
        }
        let faces = [(FontFace::Sans, dejavu::sans::regular()), (FontFace::SerifBold, dejavu::serif::bold())];
        for (face, bytes) in faces {
            let font = FontRef::try_from_slice(bytes).expect("the dejavu crate ships valid fonts");
            let scaled = font.as_scaled(PxScale::from(GLYPH_PX));
            a.ascent.insert(face, scaled.ascent());
            for c in charset() {
                let id = font.glyph_id(c);
                let advance = scaled.h_advance(id);
                let glyph = id.with_scale_and_position(PxScale::from(GLYPH_PX), ab_glyph::point(0.0, 0.0));
                let Some(outline) = font.outline_glyph(glyph) else {
                    // A space: advance only.
                    a.glyphs.insert((face, c), Glyph { rect: [0; 4], offset: [0.0; 2], advance });
                    continue;
                };
                let b = outline.px_bounds();
                let (w, h) = (b.width().ceil() as u32, b.height().ceil() as u32);
                let Some((x0, y0)) = packer.place(w, h) else { continue };
                outline.draw(|x, y, cov| a.put(x0 + x, y0 + y, cov));
                a.glyphs
                    .insert((face, c), Glyph { rect: [x0, y0, x0 + w, y0 + h], offset: [b.min.x, b.min.y], advance });
            }
        }
        a
    }

    fn put(&mut self, x: u32, y: u32, coverage: f32) {
        if x < WIDTH && y < HEIGHT {
            let i = ((y * WIDTH + x) * 4) as usize;
            let v = (coverage.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
            let alpha = v.max(self.rgba8[i + 3]);
            self.rgba8[i..i + 4].copy_from_slice(&[255, 255, 255, alpha]);
        }
    }

    pub fn glyph(&self, face: FontFace, c: char) -> Option<&Glyph> {
        self.glyphs.get(&(face, c)).or_else(|| self.glyphs.get(&(face, '?')))
    }

    /// A sprite's rectangle in normalised atlas coordinates (u0, v0, u1, v1), inset half a
    /// texel so filtering never reaches a neighbour.
    pub fn uv(&self, rect: [u32; 4]) -> [f32; 4] {
        let (w, h) = (WIDTH as f32, HEIGHT as f32);
        [(rect[0] as f32 + 0.5) / w, (rect[1] as f32 + 0.5) / h, (rect[2] as f32 - 0.5) / w, (rect[3] as f32 - 0.5) / h]
    }
}

/// The potion icon: a round flask with a neck, antialiased by a one-texel ramp.
fn potion(u: f32, v: f32) -> f32 {
    let (x, y) = (u - 0.5, v - 0.5);
    let body = 0.3 - (x * x + (y - 0.12) * (y - 0.12)).sqrt();
    let neck = (0.08 - x.abs()).min(0.16 - (y + 0.26).abs());
    let d = body.max(neck);
    (d * 64.0 + 0.5).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_printable_character_and_sprite_is_in_the_atlas() {
        let a = Atlas::build();
        for face in [FontFace::Sans, FontFace::SerifBold] {
            for c in charset() {
                let g = a.glyphs.get(&(face, c)).unwrap_or_else(|| panic!("{face:?} '{c}' missing"));
                assert!(g.advance > 0.0, "{face:?} '{c}'");
                if c != ' ' {
                    assert!(g.rect[2] > g.rect[0] && g.rect[3] > g.rect[1], "{face:?} '{c}' has no pixels");
                }
            }
        }
        assert_eq!(a.sprites.len(), 3);
        // Coverage is drawn: the 'W' holds many opaque texels.
        let w = a.glyphs[&(FontFace::Sans, 'W')].rect;
        let opaque = (w[1]..w[3])
            .flat_map(|y| (w[0]..w[2]).map(move |x| (x, y)))
            .filter(|(x, y)| a.rgba8[((y * WIDTH + x) * 4 + 3) as usize] > 200)
            .count();
        assert!(opaque > 200, "{opaque}");
        assert!(a.glyph(FontFace::Sans, '\u{263a}').is_some(), "unknown characters fall back to '?'");
    }
}
