//! Row-major f32 matrices and the products the layers need, `C = alpha * op(A) * op(B) +
//! beta * C`, all delegated to the bounds-checked kernel in [`crate::sgemm`].

use crate::sgemm::{View, ViewMut, sgemm};

/// A dense row-major matrix.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Matrix {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// `rows * cols` values, row-major.
    pub data: Vec<f32>,
}

impl Matrix {
    /// A zero matrix.
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Self {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }

    /// Wraps data; `data.len()` must equal `rows * cols`.
    pub fn from_vec(rows: usize, cols: usize, data: Vec<f32>) -> Self {
        assert_eq!(data.len(), rows * cols, "matrix data length");
        Self { rows, cols, data }
    }

    /// A 1 x 1 matrix.
    pub fn scalar(v: f32) -> Self {
        Self::from_vec(1, 1, vec![v])
    }

    /// Row `r` as a slice.
    pub fn row(&self, r: usize) -> &[f32] {
        &self.data[r * self.cols..(r + 1) * self.cols]
    }

    /// Row `r` as a mutable slice.
    pub fn row_mut(&mut self, r: usize) -> &mut [f32] {
        &mut self.data[r * self.cols..(r + 1) * self.cols]
    }

    /// Element (r, c).
    pub fn at(&self, r: usize, c: usize) -> f32 {
        self.data[r * self.cols + c]
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.data.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Adds `other` element-wise (same shape).
    pub fn add_assign(&mut self, other: &Matrix) {
        debug_assert_eq!((self.rows, self.cols), (other.rows, other.cols));
        for (a, b) in self.data.iter_mut().zip(&other.data) {
            *a += b;
        }
    }

    /// A row-major view for [`sgemm`].
    pub fn as_view(&self) -> View<'_> {
        View::row_major(&self.data, self.rows, self.cols)
    }

    /// A mutable row-major view for [`sgemm`].
    pub fn as_view_mut(&mut self) -> ViewMut<'_> {
        ViewMut::row_major(&mut self.data, self.rows, self.cols)
    }
}

/// `c = alpha * op(a) * op(b) + beta * c`, where `op(x)` is `x` or its transpose.
pub fn gemm(alpha: f32, a: &Matrix, a_t: bool, b: &Matrix, b_t: bool, beta: f32, c: &mut Matrix) {
    let av = if a_t { a.as_view().t() } else { a.as_view() };
    let bv = if b_t { b.as_view().t() } else { b.as_view() };
    sgemm(alpha, av, bv, beta, c.as_view_mut());
}

/// `c = x * w[:, cols]^T + beta * c`: a linear layer applied with a window of the weight's
/// input columns (e.g. one half of a layer whose input is a concatenation).
pub fn gemm_xwt_cols(
    x: &Matrix,
    w: &Matrix,
    cols: std::ops::Range<usize>,
    beta: f32,
    c: &mut Matrix,
) {
    let wt = w.as_view().cols(cols.start, cols.end).t();
    sgemm(1.0, x.as_view(), wt, beta, c.as_view_mut());
}

/// `dw[:, cols] += dy^T * x` (the weight gradient of [`gemm_xwt_cols`]).
pub fn gemm_grad_w_cols(dy: &Matrix, x: &Matrix, dw: &mut Matrix, cols: std::ops::Range<usize>) {
    let window = dw.as_view_mut().cols(cols.start, cols.end);
    sgemm(1.0, dy.as_view().t(), x.as_view(), 1.0, window);
}

/// `dx = dy * w[:, cols]` (the input gradient of [`gemm_xwt_cols`]).
pub fn gemm_grad_x_cols(dy: &Matrix, w: &Matrix, cols: std::ops::Range<usize>, dx: &mut Matrix) {
    let wv = w.as_view().cols(cols.start, cols.end);
    sgemm(1.0, dy.as_view(), wv, 0.0, dx.as_view_mut());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gemm_with_transposes_matches_hand_computation() {
        let a = Matrix::from_vec(2, 3, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let b = Matrix::from_vec(2, 3, vec![1.0, 0.0, 1.0, 0.0, 1.0, 0.0]);
        let mut c = Matrix::zeros(2, 2);
        gemm(1.0, &a, false, &b, true, 0.0, &mut c);
        assert_eq!(c.data, vec![4.0, 2.0, 10.0, 5.0]);
        let mut d = Matrix::zeros(3, 3);
        gemm(1.0, &a, true, &b, false, 0.0, &mut d);
        assert_eq!(d.data, vec![1.0, 4.0, 1.0, 2.0, 5.0, 2.0, 3.0, 6.0, 3.0]);
    }

    #[test]
    fn column_window_products_match_the_full_product_on_zero_padded_weights() {
        // w = [[1, 2, 3], [4, 5, 6]]; window cols 1..3 -> [[2, 3], [5, 6]].
        let w = Matrix::from_vec(2, 3, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let x = Matrix::from_vec(1, 2, vec![1.0, 10.0]);
        let mut y = Matrix::zeros(1, 2);
        gemm_xwt_cols(&x, &w, 1..3, 0.0, &mut y);
        assert_eq!(y.data, vec![32.0, 65.0]);
        let dy = Matrix::from_vec(1, 2, vec![1.0, 2.0]);
        let mut dw = Matrix::zeros(2, 3);
        gemm_grad_w_cols(&dy, &x, &mut dw, 1..3);
        assert_eq!(dw.data, vec![0.0, 1.0, 10.0, 0.0, 2.0, 20.0]);
        let mut dx = Matrix::zeros(1, 2);
        gemm_grad_x_cols(&dy, &w, 1..3, &mut dx);
        assert_eq!(dx.data, vec![12.0, 15.0]);
    }
}
