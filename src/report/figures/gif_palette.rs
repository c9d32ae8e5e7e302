//! One fixed GIF palette for every frame of an animation, built once from
//! the colours the animation draws with, and a fast map from a frame's RGB
//! pixels to its indices.
//!
//! Why: quantising each frame anew (NeuQuant, `gif::Frame::from_rgb_speed`)
//! took about 19 ms of a frame's 20 (30 s for 600 frames). The animation's
//! colours are known: white, the grid, the inks, and the drawing library's
//! blends of an ink over a background (anti-aliased text and circle edges,
//! the translucent trail). The palette holds those exactly, so each of them
//! comes back from the GIF with the same bytes; any other pixel (a blend
//! over a blend) takes the nearest entry.

/// An RGB colour.
pub(super) type Rgb = [u8; 3];

/// The drawing library's (plotters-bitmap's) blend of `ink` at `alpha` over
/// `bg`, with its integer arithmetic, so that a palette entry equals the
/// pixel it stands for bit for bit.
pub(super) fn blend(bg: Rgb, ink: Rgb, alpha: f64) -> Rgb {
    if alpha >= 1.0 - 1.0 / 256.0 {
        return ink;
    }
    if alpha <= 0.0 {
        return bg;
    }
    let a = (alpha * 256.0).floor() as u64;
    let mut out = bg;
    for (o, &n) in out.iter_mut().zip(&ink) {
        if n > *o {
            *o += (u64::from(n - *o) * a / 256) as u8;
        } else {
            *o -= (u64::from(*o - n) * a / 256) as u8;
        }
    }
    out
}

/// Entries of the direct-mapped cache of [`Palette::index`] (a power of 2).
const CACHE: usize = 1 << 12;

/// A palette of at most 256 colours and a cache of the pixels already
/// mapped.
pub(super) struct Palette {
    colors: Vec<Rgb>,
    /// (pixel as 0x01RRGGBB, index); 0 marks an empty slot.
    cache: Vec<(u32, u8)>,
}

impl Palette {
    /// The palette of `exact` colours (kept as they are, in this order,
    /// duplicates dropped), then of each (background, ink, levels) blend
    /// ramp: the ink at alpha i / levels over the background for i in
    /// 1..levels, until 256 colours.
    pub(super) fn new(exact: &[Rgb], ramps: &[(Rgb, Rgb, u32)]) -> Palette {
        let mut colors: Vec<Rgb> = Vec::with_capacity(256);
        let mut add = |c: Rgb| {
            if colors.len() < 256 && !colors.contains(&c) {
                colors.push(c);
            }
        };
        exact.iter().copied().for_each(&mut add);
        for &(bg, ink, levels) in ramps {
            for i in 1..levels {
                add(blend(bg, ink, f64::from(i) / f64::from(levels)));
            }
        }
        Palette {
            colors,
            cache: vec![(0, 0); CACHE],
        }
    }

    /// The palette as the GIF's global colour table: r, g, b per entry.
    pub(super) fn table(&self) -> Vec<u8> {
        self.colors.iter().flatten().copied().collect()
    }

    /// The colours, in index order.
    #[cfg(test)]
    pub(super) fn colors(&self) -> &[Rgb] {
        &self.colors
    }

    /// The index of the entry nearest `c` (squared RGB distance; the first
    /// of equals), exact when `c` is in the palette.
    pub(super) fn index(&mut self, c: Rgb) -> u8 {
        let key = 0x0100_0000 | u32::from(c[0]) << 16 | u32::from(c[1]) << 8 | u32::from(c[2]);
        // Fibonacci hashing of the 24 bits into the cache's 12.
        let slot = (key.wrapping_mul(0x9E37_79B9) >> 20) as usize % CACHE;
        if self.cache[slot].0 == key {
            return self.cache[slot].1;
        }
        let d = |p: &Rgb| -> u32 {
            (0..3)
                .map(|i| (i32::from(p[i]) - i32::from(c[i])).pow(2) as u32)
                .sum()
        };
        let mut best = (u32::MAX, 0u8);
        for (i, p) in self.colors.iter().enumerate() {
            let di = d(p);
            if di < best.0 {
                best = (di, i as u8);
            }
        }
        self.cache[slot] = (key, best.1);
        best.1
    }

    /// The indices of an RGB frame (3 bytes a pixel) into `out`.
    pub(super) fn map_frame(&mut self, rgb: &[u8], out: &mut Vec<u8>) {
        out.clear();
        out.reserve(rgb.len() / 3);
        // Most pixels repeat their left neighbour (white, the grid, a
        // segment): reuse its index without a lookup.
        let mut last: Option<(Rgb, u8)> = None;
        for p in rgb.chunks_exact(3) {
            let c = [p[0], p[1], p[2]];
            let i = match last {
                Some((lc, li)) if lc == c => li,
                _ => self.index(c),
            };
            last = Some((c, i));
            out.push(i);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blend_ends_and_middle() {
        let (w, k) = ([255; 3], [0; 3]);
        assert_eq!(blend(w, k, 1.0), k);
        assert_eq!(blend(w, k, 0.0), w);
        // 255 - 255 * 25 / 256 (0.1 * 256 floored), as plotters-bitmap.
        assert_eq!(blend(w, k, 0.1), [231; 3]);
    }

    #[test]
    fn exact_colours_map_to_themselves_and_others_to_the_nearest() {
        let red = [214, 39, 40];
        let mut p = Palette::new(&[[255; 3], [0; 3], red], &[([255; 3], [0; 3], 4)]);
        assert_eq!(p.colors().len(), 6);
        for (i, &c) in p.colors().to_vec().iter().enumerate() {
            assert_eq!(p.index(c) as usize, i);
        }
        assert_eq!(p.index([250, 40, 30]), 2);
        assert_eq!(p.index([1, 2, 3]), 1);
        let mut out = Vec::new();
        p.map_frame(
            &[255, 255, 255, 255, 255, 255, 214, 39, 40, 0, 0, 0],
            &mut out,
        );
        assert_eq!(out, [0, 0, 2, 1]);
        assert_eq!(p.table().len(), 18);
    }

    #[test]
    fn at_most_256_colours() {
        let p = Palette::new(
            &[[255; 3]],
            &[([255; 3], [0; 3], 200), ([0; 3], [255, 0, 0], 200)],
        );
        assert_eq!(p.colors().len(), 256);
    }
}
