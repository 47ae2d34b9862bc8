//! Plants: the physical systems, written as `x' = f(x) + g(x) u`.

pub mod auv;
pub mod second_order;
pub mod surface;
pub mod yaw;
