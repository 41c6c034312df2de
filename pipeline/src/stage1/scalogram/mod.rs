//! Scalogram images (eqs 9–15): `|W|²` → colormap → grayscale → resize.
//!
//! - [`viridis`]: the colormap table and where it comes from.
//! - [`gray`]: eqs 10–12, a scalogram to a grayscale image through the colormap.
//! - [`resize`]: eq 14, nearest-neighbour resizing of one channel to `ζ × ζ`.
//!
//! Stacking `c'` channels (eq 13) is bookkeeping over consecutive frames and
//! lives with the frame sequence in [`crate::stage1::pipeline`] and
//! [`crate::stage1::streaming`].

pub mod gray;
pub mod resize;
pub mod viridis;

pub use gray::GrayMapper;
pub use resize::NearestResize;
