//! How far an image is from the reference: FLIP (NVIDIA's perceptual metric, the `nv-flip`
//! crate), PSNR and the worst tile's mean FLIP; and the box filter that brings the supersampled
//! reference down to size.

/// Edge of the tiles whose mean FLIP gives the worst-tile figure.
const TILE: u32 = 32;

fn srgb_to_linear(v: u8) -> f32 {
    let c = v as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.0031308 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
    (s * 255.0 + 0.5) as u8
}

/// Box-filters an image `factor` times smaller in each direction, averaging in linear light.
pub(super) fn downsample(img: &image::RgbaImage, factor: u32) -> image::RgbaImage {
    let (w, h) = (img.width() / factor, img.height() / factor);
    let lut: Vec<f32> = (0..=255u8).map(srgb_to_linear).collect();
    image::RgbaImage::from_fn(w, h, |x, y| {
        let mut acc = [0.0f32; 3];
        for dy in 0..factor {
            for dx in 0..factor {
                let p = img.get_pixel(x * factor + dx, y * factor + dy);
                for c in 0..3 {
                    acc[c] += lut[p.0[c] as usize];
                }
            }
        }
        let n = (factor * factor) as f32;
        image::Rgba([linear_to_srgb(acc[0] / n), linear_to_srgb(acc[1] / n), linear_to_srgb(acc[2] / n), 255])
    })
}

/// (mean FLIP, PSNR in dB, worst tile's mean FLIP) of `test` against `reference`.
pub(super) fn compare(reference: &image::RgbaImage, test: &image::RgbaImage) -> (f64, f64, f64) {
    let (w, h) = reference.dimensions();
    let rgb = |img: &image::RgbaImage| -> Vec<u8> { img.pixels().flat_map(|p| [p.0[0], p.0[1], p.0[2]]).collect() };
    let (a, b) = (rgb(reference), rgb(test));
    let mse = a.iter().zip(&b).map(|(x, y)| (*x as f64 - *y as f64).powi(2)).sum::<f64>() / a.len().max(1) as f64;
    let psnr = if mse <= 0.0 { 99.0 } else { (10.0 * (255.0f64 * 255.0 / mse).log10()).min(99.0) };
    let error = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, &a),
        nv_flip::FlipImageRgb8::with_data(w, h, &b),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    )
    .to_vec();
    let mean = error.iter().map(|e| *e as f64).sum::<f64>() / error.len().max(1) as f64;
    let mut worst = 0.0f64;
    for ty in 0..h.div_ceil(TILE) {
        for tx in 0..w.div_ceil(TILE) {
            let (mut sum, mut n) = (0.0f64, 0u32);
            for y in ty * TILE..((ty + 1) * TILE).min(h) {
                for x in tx * TILE..((tx + 1) * TILE).min(w) {
                    sum += error[(y * w + x) as usize] as f64;
                    n += 1;
                }
            }
            worst = worst.max(sum / n.max(1) as f64);
        }
    }
    (mean, psnr, worst)
}
