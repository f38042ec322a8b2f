//! socnav-nn: the small dense networks of socially aware navigation, without a framework.
//!
//! Value networks here are a few fixed MLPs, an attention pooling and an LSTM, evaluated
//! on a few hundred rows at a time. [`Matrix`] + [`gemm`](fn@gemm) (SIMD sgemm) carry the FLOPs;
//! [`Tape`] records a forward pass and back-propagates through it; `layers` has [`Linear`] /
//! [`Mlp`] / [`Lstm`] with PyTorch names and initialisation; [`Sgd`] is PyTorch's momentum SGD,
//! [`Adam`] PyTorch's Adam with its defaults;
//! [`TensorFile`] reads and writes safetensors atomically. The modules are private and
//! everything public is re-exported here, except [`sgemm`], the raw kernel under [`gemm`](fn@gemm)
//! (strided views and the packing kernel), kept as its own namespace.

mod adam;
mod layers;
mod matrix;
mod optim;
mod params;
pub mod sgemm;
mod tape;
mod tensor_file;

pub use adam::Adam;
pub use layers::{Linear, Lstm, Mlp};
pub use matrix::{Matrix, gemm};
pub use optim::Sgd;
pub use params::{Grads, ParamId, ParamSet, SplitMix64};
pub use tape::{Groups, Tape, TapePool, Var};
pub use tensor_file::{TensorFile, TensorFileError};
