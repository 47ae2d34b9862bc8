//! Plants: the physical systems, written as `x' = f(x) + g(x) u`.

pub mod second_order;
pub mod yaw;
