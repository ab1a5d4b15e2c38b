//! FFT-based discrete convolution of grid fields with Toeplitz influence kernels (the fast
//! matrix–vector product of Polonsky & Keer 1999 / Liu, Wang & Liu 2000: zero-padding to at
//! least (2nx − 1) × (2ny − 1) removes the periodic wrap-around). Each padded length is the
//! smallest even 2^a·3^b·5^c at or above 2n − 1 ([`fft_len`]): a transform of a length with a
//! large prime factor (2n = 46 = 2·23) costs several times one of a smooth length (48).
//!
//! The 2-D transforms are done as 1-D passes (x along the rows, then y along the columns of a
//! column-major spectrum buffer) and skip what is known to be zero or not needed: only the ny
//! data rows are transformed in x on the way in and only the ny output rows on the way out.
//! A real field ([`Fft2::conv_real`]) uses the Hermitian symmetry of its spectrum: two rows are
//! transformed as one complex row, and only the px/2 + 1 non-redundant columns in y. Two real
//! fields with a 2 × 2 kernel ([`Fft2::conv_pair`], the tangential problem) are packed as one
//! complex field p_x + i·p_y and separated in the spectrum. Plans and buffers are made once per
//! grid shape; a product allocates nothing.

use rustfft::{num_complex::Complex, Fft, FftPlanner};
use std::sync::Arc;

use super::influence::InfluenceCoefficients;

type C64 = Complex<f64>;
const ZERO: C64 = Complex { re: 0.0, im: 0.0 };

/// The padded transform length for n data points along one axis: the smallest even
/// 2^a·3^b·5^c ≥ 2n − 1 (a Toeplitz kernel spans the offsets −(n − 1)…n − 1).
pub(crate) fn fft_len(n: usize) -> usize {
    let smooth = |mut m: usize| {
        for p in [2, 3, 5] {
            while m % p == 0 {
                m /= p;
            }
        }
        m == 1
    };
    let mut m = (2 * n).saturating_sub(1).max(2);
    while m % 2 != 0 || !smooth(m) {
        m += 1;
    }
    m
}

/// Zero-padded 2-D FFT engine for one grid shape (nx × ny data, px × py transform,
/// p = [`fft_len`]`(n)`).
pub(crate) struct Fft2 {
    nx: usize,
    ny: usize,
    px: usize,
    py: usize,
    fwd_x: Arc<dyn Fft<f64>>,
    inv_x: Arc<dyn Fft<f64>>,
    fwd_y: Arc<dyn Fft<f64>>,
    inv_y: Arc<dyn Fft<f64>>,
    row: Vec<C64>,
    /// spectrum, column-major: col[kx·py + y]
    col: Vec<C64>,
    scratch: Vec<C64>,
}

impl Fft2 {
    pub(crate) fn new(nx: usize, ny: usize) -> Self {
        let (px, py) = (fft_len(nx), fft_len(ny));
        let mut planner = FftPlanner::new();
        let fwd_x = planner.plan_fft_forward(px);
        let inv_x = planner.plan_fft_inverse(px);
        let fwd_y = planner.plan_fft_forward(py);
        let inv_y = planner.plan_fft_inverse(py);
        let scratch_len = [&fwd_x, &inv_x, &fwd_y, &inv_y]
            .iter()
            .map(|f| f.get_inplace_scratch_len())
            .max()
            .unwrap_or(0);
        Self {
            nx,
            ny,
            px,
            py,
            fwd_x,
            inv_x,
            fwd_y,
            inv_y,
            row: vec![ZERO; px],
            col: vec![ZERO; px * py],
            scratch: vec![ZERO; scratch_len],
        }
    }

    /// Full spectrum (column-major, px·py) of the kernel k(ox, oy), |ox| < nx, |oy| < ny, placed
    /// periodically on the padded grid. Allocates (once per grid shape).
    pub(crate) fn kernel_hat(&mut self, k: impl Fn(isize, isize) -> f64) -> Vec<C64> {
        let (nx, ny, px, py) = (self.nx as isize, self.ny as isize, self.px, self.py);
        for y in 0..py {
            let oy = if (y as isize) < ny {
                y as isize
            } else {
                y as isize - py as isize
            };
            self.row.iter_mut().for_each(|c| *c = ZERO);
            if oy.abs() < ny {
                for x in 0..px {
                    let ox = if (x as isize) < nx {
                        x as isize
                    } else {
                        x as isize - px as isize
                    };
                    if ox.abs() < nx {
                        self.row[x] = Complex::new(k(ox, oy), 0.0);
                    }
                }
            }
            self.fwd_x
                .process_with_scratch(&mut self.row, &mut self.scratch);
            for kx in 0..px {
                self.col[kx * py + y] = self.row[kx];
            }
        }
        for kx in 0..px {
            self.fwd_y
                .process_with_scratch(&mut self.col[kx * py..(kx + 1) * py], &mut self.scratch);
        }
        self.col.clone()
    }

    /// out = K ∗ p for a real field p (nx × ny, row-major) and a kernel spectrum `khat`
    /// (from [`Self::kernel_hat`] of a real kernel).
    pub(crate) fn conv_real(&mut self, khat: &[C64], p: &[f64], out: &mut [f64]) {
        let (nx, ny, px, py) = (self.nx, self.ny, self.px, self.py);
        let h = px / 2 + 1;
        let half = Complex::new(0.5, 0.0);
        let mhalf_i = Complex::new(0.0, -0.5);
        // x pass: rows r0, r1 as one complex row, separated by the Hermitian symmetry
        for r0 in (0..ny).step_by(2) {
            let r1 = r0 + 1;
            for x in 0..nx {
                let b = if r1 < ny { p[r1 * nx + x] } else { 0.0 };
                self.row[x] = Complex::new(p[r0 * nx + x], b);
            }
            self.row[nx..].iter_mut().for_each(|c| *c = ZERO);
            self.fwd_x
                .process_with_scratch(&mut self.row, &mut self.scratch);
            for kx in 0..h {
                let a = self.row[kx];
                let b = self.row[(px - kx) % px].conj();
                self.col[kx * py + r0] = (a + b) * half;
                if r1 < ny {
                    self.col[kx * py + r1] = (a - b) * mhalf_i;
                }
            }
        }
        // y pass, kernel, inverse y pass on the non-redundant columns
        for kx in 0..h {
            let c = &mut self.col[kx * py..(kx + 1) * py];
            c[ny..].iter_mut().for_each(|v| *v = ZERO);
            self.fwd_y.process_with_scratch(c, &mut self.scratch);
            for (v, k) in c.iter_mut().zip(&khat[kx * py..(kx + 1) * py]) {
                *v *= *k;
            }
            self.inv_y.process_with_scratch(c, &mut self.scratch);
        }
        // inverse x pass of the ny output rows, two at a time
        let scale = 1.0 / (px * py) as f64;
        for r0 in (0..ny).step_by(2) {
            let r1 = r0 + 1;
            let r1c = r1.min(ny - 1);
            for kx in 0..px {
                let (s0, s1) = if kx < h {
                    (self.col[kx * py + r0], self.col[kx * py + r1c])
                } else {
                    let m = (px - kx) * py;
                    (self.col[m + r0].conj(), self.col[m + r1c].conj())
                };
                self.row[kx] = Complex::new(s0.re - s1.im, s0.im + s1.re);
            }
            self.inv_x
                .process_with_scratch(&mut self.row, &mut self.scratch);
            for x in 0..nx {
                out[r0 * nx + x] = self.row[x].re * scale;
                if r1 < ny {
                    out[r1 * nx + x] = self.row[x].im * scale;
                }
            }
        }
    }

    /// (tx, ty) = K ∗ (px, py) with the 2 × 2 kernel [[kxx, kxy], [kxy, kyy]] (spectra of real kernels).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn conv_pair(
        &mut self,
        kxx: &[C64],
        kyy: &[C64],
        kxy: &[C64],
        qx: &[f64],
        qy: &[f64],
        tx: &mut [f64],
        ty: &mut [f64],
    ) {
        let (nx, ny, px, py) = (self.nx, self.ny, self.px, self.py);
        for y in 0..ny {
            for x in 0..nx {
                self.row[x] = Complex::new(qx[y * nx + x], qy[y * nx + x]);
            }
            self.row[nx..].iter_mut().for_each(|c| *c = ZERO);
            self.fwd_x
                .process_with_scratch(&mut self.row, &mut self.scratch);
            for kx in 0..px {
                self.col[kx * py + y] = self.row[kx];
            }
        }
        for kx in 0..px {
            let c = &mut self.col[kx * py..(kx + 1) * py];
            c[ny..].iter_mut().for_each(|v| *v = ZERO);
            self.fwd_y.process_with_scratch(c, &mut self.scratch);
        }
        // separate Z = Px + i Py with Px(−k) = conj Px(k), apply the kernel, repack W = Tx + i Ty
        let half = Complex::new(0.5, 0.0);
        let mhalf_i = Complex::new(0.0, -0.5);
        let iu = Complex::new(0.0, 1.0);
        for kx in 0..px {
            let mx = (px - kx) % px;
            for ky in 0..py {
                let i = kx * py + ky;
                let j = mx * py + (py - ky) % py;
                if j < i {
                    continue;
                }
                let z = self.col[i];
                let zm = self.col[j].conj();
                let pxk = (z + zm) * half;
                let pyk = (z - zm) * mhalf_i;
                let wi = (kxx[i] * pxk + kxy[i] * pyk) + iu * (kxy[i] * pxk + kyy[i] * pyk);
                if j != i {
                    let (pxm, pym) = (pxk.conj(), pyk.conj());
                    let wj = (kxx[j] * pxm + kxy[j] * pym) + iu * (kxy[j] * pxm + kyy[j] * pym);
                    self.col[j] = wj;
                }
                self.col[i] = wi;
            }
        }
        for kx in 0..px {
            self.inv_y
                .process_with_scratch(&mut self.col[kx * py..(kx + 1) * py], &mut self.scratch);
        }
        let scale = 1.0 / (px * py) as f64;
        for y in 0..ny {
            for kx in 0..px {
                self.row[kx] = self.col[kx * py + y];
            }
            self.inv_x
                .process_with_scratch(&mut self.row, &mut self.scratch);
            for x in 0..nx {
                tx[y * nx + x] = self.row[x].re * scale;
                ty[y * nx + x] = self.row[x].im * scale;
            }
        }
    }
}

/// Convolver for one grid shape with the normal (Boussinesq) kernel.
pub(crate) struct FftConvolver {
    fft: Fft2,
    kernel_hat: Vec<C64>,
}

impl FftConvolver {
    pub(crate) fn new(ic: &InfluenceCoefficients) -> Self {
        let mut fft = Fft2::new(ic.nx, ic.ny);
        let kernel_hat = fft.kernel_hat(|ox, oy| ic.nn[ic.idx(ox, oy)]);
        Self { fft, kernel_hat }
    }

    /// out = A·p on the nx × ny grid.
    pub(crate) fn apply(&mut self, p: &[f64], out: &mut [f64]) {
        self.fft.conv_real(&self.kernel_hat, p, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense(nx: usize, ny: usize, k: &dyn Fn(isize, isize) -> f64, p: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; nx * ny];
        for iy in 0..ny {
            for ix in 0..nx {
                let mut s = 0.0;
                for jy in 0..ny {
                    for jx in 0..nx {
                        s += k(ix as isize - jx as isize, iy as isize - jy as isize)
                            * p[jy * nx + jx];
                    }
                }
                out[iy * nx + ix] = s;
            }
        }
        out
    }

    /// The FFT products equal the dense Toeplitz products (odd and even row counts,
    /// non-symmetric kernels).
    /// Smallest even 5-smooth length ≥ 2n − 1.
    #[test]
    fn padded_lengths_are_smooth_and_long_enough() {
        let expect = [
            (1, 2),
            (2, 4),
            (3, 6),
            (13, 30),
            (23, 48),
            (24, 48),
            (31, 64),
            (40, 80),
        ];
        for (n, m) in expect {
            assert_eq!(fft_len(n), m, "n = {n}");
        }
        for n in 1..200 {
            let m = fft_len(n);
            assert!(
                m >= 2 * n - 1 && m % 2 == 0 && m <= 2 * n + 2 * n / 4 + 2,
                "{n} -> {m}"
            );
        }
    }

    /// The FFT products equal the dense Toeplitz products (odd and even row counts,
    /// non-symmetric kernels; padded lengths equal to 2n, e.g. n = 6 → 12, and above it,
    /// n = 13 → 30, n = 23 → 48).
    #[test]
    fn fft_products_match_dense() {
        for (nx, ny) in [
            (5usize, 4usize),
            (6, 7),
            (1, 3),
            (4, 1),
            (13, 23),
            (23, 17),
            (16, 9),
        ] {
            let kxx =
                |ox: isize, oy: isize| 1.0 / (1.0 + (ox - 1).abs() as f64 + 2.0 * (oy * oy) as f64);
            let kyy =
                |ox: isize, oy: isize| 0.3 * ox as f64 + 1.0 / (1.0 + (ox * ox + oy * oy) as f64);
            let kxy = |ox: isize, oy: isize| 0.01 * (ox * oy) as f64 + 0.2 * oy as f64;
            let n = nx * ny;
            let qx: Vec<f64> = (0..n).map(|i| ((i * 7) % 11) as f64 - 4.0).collect();
            let qy: Vec<f64> = (0..n).map(|i| ((i * 5) % 13) as f64 * 0.5 - 2.0).collect();
            let mut f = Fft2::new(nx, ny);
            let (hxx, hyy, hxy) = (f.kernel_hat(kxx), f.kernel_hat(kyy), f.kernel_hat(kxy));
            let mut out = vec![0.0; n];
            f.conv_real(&hxx, &qx, &mut out);
            let d = dense(nx, ny, &kxx, &qx);
            for i in 0..n {
                assert!((out[i] - d[i]).abs() < 1e-10, "{nx}x{ny} real {i}");
            }
            let (mut tx, mut ty) = (vec![0.0; n], vec![0.0; n]);
            f.conv_pair(&hxx, &hyy, &hxy, &qx, &qy, &mut tx, &mut ty);
            let (a, b) = (dense(nx, ny, &kxx, &qx), dense(nx, ny, &kxy, &qy));
            let (c, e) = (dense(nx, ny, &kxy, &qx), dense(nx, ny, &kyy, &qy));
            for i in 0..n {
                assert!((tx[i] - a[i] - b[i]).abs() < 1e-10, "{nx}x{ny} tx {i}");
                assert!((ty[i] - c[i] - e[i]).abs() < 1e-10, "{nx}x{ny} ty {i}");
            }
        }
    }
}
