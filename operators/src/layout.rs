//! Memory-layout helpers shared by the transforms and the batched fallback: parallel blocked
//! transposes.

use rayon::prelude::*;

const TILE: usize = 32;
const MICRO: usize = 4;

/// For each of `blocks` consecutive row-major `rows x cols` matrices in `src`, writes its transpose
/// (`cols x rows`) to the same block of `dst`. Parallel over tiles of destination rows; cache-blocked.
pub(crate) fn transpose_blocks<T: Copy + Send + Sync>(
    dst: &mut [T],
    src: &[T],
    blocks: usize,
    rows: usize,
    cols: usize,
) {
    let size = rows * cols;
    debug_assert!(dst.len() >= blocks * size && src.len() >= blocks * size);
    if size == 0 {
        return;
    }
    for b in 0..blocks {
        let s = &src[b * size..(b + 1) * size];
        let d = &mut dst[b * size..(b + 1) * size];
        // Destination row c holds source column c. Each task owns TILE destination rows and walks
        // MICRO x MICRO blocks: MICRO contiguous reads from each of MICRO source rows, scattered to
        // MICRO destination rows. Few lines are live at once, so power-of-two strides do not thrash
        // one L1 set (measured on 512 x 512 c32: MICRO = 4 takes ~0.45 ms, 8 ~0.7 ms, 32 ~0.76 ms).
        d.par_chunks_mut(rows * TILE)
            .enumerate()
            .with_min_len((1 << 14) / (rows * TILE).max(1) + 1)
            .for_each(|(t, chunk)| {
                let c0 = t * TILE;
                let nc = chunk.len() / rows;
                for r0 in (0..rows).step_by(MICRO) {
                    let r1 = (r0 + MICRO).min(rows);
                    for m0 in (0..nc).step_by(MICRO) {
                        let m1 = (m0 + MICRO).min(nc);
                        for r in r0..r1 {
                            let srow = &s[r * cols + c0 + m0..r * cols + c0 + m1];
                            for (dm, &v) in srow.iter().enumerate() {
                                chunk[(m0 + dm) * rows + r] = v;
                            }
                        }
                    }
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transposes_each_block() {
        let (b, r, c) = (3, 37, 70);
        let src: Vec<usize> = (0..b * r * c).collect();
        let mut dst = vec![0; b * r * c];
        transpose_blocks(&mut dst, &src, b, r, c);
        for k in 0..b {
            for i in 0..r {
                for j in 0..c {
                    assert_eq!(dst[k * r * c + j * r + i], src[k * r * c + i * c + j]);
                }
            }
        }
    }
}
