//! The one heavy kernel, `dst = beta * dst + alpha * lhs * rhs` on strided f32 views, behind a
//! safe, bounds-checked interface.
//!
//! The product is delegated to the `gemm` crate, which dispatches at run time to AVX-512
//! (x86-64-v4), AVX2+FMA or scalar micro-kernels. On this project's machine (AVX-512 Xeon)
//! it was measured 1.1-1.3x faster than `matrixmultiply`'s AVX2 kernel on the value networks'
//! shapes (e.g. 1620 x 150 x 100: 371 us vs 426 us) and bit-identical to it on every shape
//! with more than one output column. `gemm` only offers a raw-pointer entry point; this
//! module is the single place in the workspace that calls it, and it checks every index the
//! kernel can touch before the call.
#![allow(unsafe_code)]

/// A read-only strided matrix view: element `(r, c)` is `data[r * row_stride + c * col_stride]`.
#[derive(Clone, Copy, Debug)]
pub struct View<'a> {
    /// The backing values.
    pub data: &'a [f32],
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// Distance between consecutive rows.
    pub row_stride: usize,
    /// Distance between consecutive columns.
    pub col_stride: usize,
}

/// A mutable strided matrix view (same layout rules as [`View`]).
#[derive(Debug)]
pub struct ViewMut<'a> {
    /// The backing values.
    pub data: &'a mut [f32],
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// Distance between consecutive rows.
    pub row_stride: usize,
    /// Distance between consecutive columns.
    pub col_stride: usize,
}

impl<'a> View<'a> {
    /// A dense row-major `rows x cols` view of `data`.
    pub fn row_major(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self {
            data,
            rows,
            cols,
            row_stride: cols,
            col_stride: 1,
        }
    }

    /// The transpose (no copy).
    pub fn t(self) -> Self {
        Self {
            rows: self.cols,
            cols: self.rows,
            row_stride: self.col_stride,
            col_stride: self.row_stride,
            ..self
        }
    }

    /// Columns `start..end` (no copy).
    pub fn cols(self, start: usize, end: usize) -> Self {
        assert!(
            start <= end && end <= self.cols,
            "column window out of range"
        );
        let offset = if end > start {
            start * self.col_stride
        } else {
            0
        };
        Self {
            data: &self.data[offset.min(self.data.len())..],
            cols: end - start,
            ..self
        }
    }

    fn fits(&self) -> bool {
        fits(
            self.data.len(),
            self.rows,
            self.cols,
            self.row_stride,
            self.col_stride,
        )
    }
}

impl<'a> ViewMut<'a> {
    /// A dense row-major `rows x cols` view of `data`.
    pub fn row_major(data: &'a mut [f32], rows: usize, cols: usize) -> Self {
        Self {
            data,
            rows,
            cols,
            row_stride: cols,
            col_stride: 1,
        }
    }

    /// Columns `start..end` (no copy).
    pub fn cols(self, start: usize, end: usize) -> Self {
        assert!(
            start <= end && end <= self.cols,
            "column window out of range"
        );
        let offset = if end > start {
            start * self.col_stride
        } else {
            0
        };
        let len = self.data.len();
        Self {
            data: &mut self.data[offset.min(len)..],
            cols: end - start,
            rows: self.rows,
            row_stride: self.row_stride,
            col_stride: self.col_stride,
        }
    }

    fn fits(&self) -> bool {
        fits(
            self.data.len(),
            self.rows,
            self.cols,
            self.row_stride,
            self.col_stride,
        )
    }
}

/// Whether every element of a `rows x cols` strided view lies inside a slice of length `len`.
fn fits(len: usize, rows: usize, cols: usize, row_stride: usize, col_stride: usize) -> bool {
    if rows == 0 || cols == 0 {
        return true;
    }
    let last = (rows - 1).checked_mul(row_stride).and_then(|a| {
        (cols - 1)
            .checked_mul(col_stride)
            .and_then(|b| a.checked_add(b))
    });
    matches!(last, Some(last) if last < len && row_stride <= isize::MAX as usize && col_stride <= isize::MAX as usize)
}

/// `dst = beta * dst + alpha * lhs * rhs`; with `beta == 0` the old contents of `dst` are not
/// read (so they may be anything, NaN included).
///
/// # Panics
/// If the shapes do not chain (`lhs` is m x k, `rhs` k x n, `dst` m x n) or a view reaches
/// outside its slice: programming errors, checked once per call (O(1)).
pub fn sgemm(alpha: f32, lhs: View<'_>, rhs: View<'_>, beta: f32, dst: ViewMut<'_>) {
    assert_eq!(lhs.cols, rhs.rows, "sgemm inner dimensions");
    assert_eq!(
        (lhs.rows, rhs.cols),
        (dst.rows, dst.cols),
        "sgemm output shape"
    );
    assert!(
        lhs.fits() && rhs.fits() && dst.fits(),
        "sgemm view out of bounds"
    );
    let (m, n, k) = (dst.rows, dst.cols, lhs.cols);
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        // An empty sum: dst = beta * dst.
        for r in 0..m {
            for c in 0..n {
                let v = &mut dst.data[r * dst.row_stride + c * dst.col_stride];
                *v = if beta == 0.0 { 0.0 } else { beta * *v };
            }
        }
        return;
    }
    // SAFETY: every element the kernel reads or writes is `base + r * rs + c * cs` with
    // r < rows, c < cols of its view, and `fits` checked that the largest such offset is
    // inside the view's slice (strides are non-negative and fit in isize). `dst` is borrowed
    // mutably and `lhs`/`rhs` immutably, so the destination cannot alias the operands.
    // `Parallelism::None` keeps the call on this thread.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.data.as_mut_ptr(),
            dst.col_stride as isize,
            dst.row_stride as isize,
            beta != 0.0,
            lhs.data.as_ptr(),
            lhs.col_stride as isize,
            lhs.row_stride as isize,
            rhs.data.as_ptr(),
            rhs.col_stride as isize,
            rhs.row_stride as isize,
            beta,
            alpha,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(a: View<'_>, b: View<'_>) -> Vec<f32> {
        let mut out = vec![0.0; a.rows * b.cols];
        for r in 0..a.rows {
            for c in 0..b.cols {
                let mut s = 0.0f64;
                for i in 0..a.cols {
                    s += a.data[r * a.row_stride + i * a.col_stride] as f64
                        * b.data[i * b.row_stride + c * b.col_stride] as f64;
                }
                out[r * b.cols + c] = s as f32;
            }
        }
        out
    }

    #[test]
    fn products_with_transposes_and_windows_match_a_naive_triple_loop() {
        let (m, k, n) = (37, 29, 23);
        let a: Vec<f32> = (0..m * k).map(|i| ((i * 7) % 11) as f32 - 5.0).collect();
        let w: Vec<f32> = (0..n * (k + 4))
            .map(|i| ((i * 3) % 13) as f32 - 6.0)
            .collect();
        let av = View::row_major(&a, m, k);
        // rhs = w[:, 2..2 + k]^T, a strided window of a wider weight.
        let wv = View::row_major(&w, n, k + 4).cols(2, 2 + k).t();
        let expected = naive(av, wv);
        let mut c = vec![f32::NAN; m * n];
        sgemm(1.0, av, wv, 0.0, ViewMut::row_major(&mut c, m, n));
        assert_eq!(c, expected);
        // beta = 1 accumulates.
        sgemm(1.0, av, wv, 1.0, ViewMut::row_major(&mut c, m, n));
        let doubled: Vec<f32> = expected.iter().map(|v| 2.0 * v).collect();
        assert_eq!(c, doubled);
    }

    #[test]
    fn an_empty_inner_dimension_scales_the_destination() {
        let mut c = vec![3.0; 4];
        sgemm(
            1.0,
            View::row_major(&[], 2, 0),
            View::row_major(&[], 0, 2),
            0.5,
            ViewMut::row_major(&mut c, 2, 2),
        );
        assert_eq!(c, vec![1.5; 4]);
    }

    #[test]
    #[should_panic(expected = "out of bounds")]
    fn a_view_larger_than_its_slice_is_refused() {
        let a = vec![0.0; 5];
        let mut c = vec![0.0; 4];
        sgemm(
            1.0,
            View::row_major(&a, 2, 3),
            View::row_major(&a, 3, 2),
            0.0,
            ViewMut::row_major(&mut c, 2, 2),
        );
    }
}
