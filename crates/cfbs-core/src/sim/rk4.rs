//! Classical fourth-order Runge-Kutta steps of a closed loop in one mode.

use crate::system::ClosedLoop;

/// Reusable buffers for [`Rk4::step`]: no allocation per step.
#[derive(Clone, Debug)]
pub struct Rk4 {
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    readout: Vec<f64>,
}

impl Rk4 {
    /// Buffers for a state of length `n` and a readout of `readout` numbers
    /// ([`ClosedLoop::readout_names`]).
    pub fn new(n: usize, readout: usize) -> Self {
        Self {
            k: std::array::from_fn(|_| vec![0.0; n]),
            tmp: vec![0.0; n],
            readout: vec![0.0; readout],
        }
    }

    /// The first stage of the last step: the field at its start.
    pub fn first_stage(&self) -> &[f64] {
        &self.k[0]
    }

    /// The loop's readout from the first stage of the last step
    /// ([`ClosedLoop::field_and_readout`]).
    pub fn first_readout(&self) -> &[f64] {
        &self.readout
    }

    /// Writes into `out` the RK4 step of length `h` from `(t, z)` in `mode`.
    pub fn step<S: ClosedLoop>(&mut self, sys: &S, mode: &S::Mode, t: f64, z: &[f64], h: f64, out: &mut [f64]) {
        let [k1, k2, k3, k4] = &mut self.k;
        let tmp = &mut self.tmp;
        // (element by element over zipped slices: no bounds checks, and vector lanes)
        let stage = |tmp: &mut [f64], k: &[f64], c: f64| {
            for ((s, zi), ki) in tmp.iter_mut().zip(z).zip(k) {
                *s = zi + c * ki;
            }
        };
        sys.field_and_readout(mode, t, z, k1, &mut self.readout);
        stage(tmp, k1, 0.5 * h);
        sys.field(mode, t + 0.5 * h, tmp, k2);
        stage(tmp, k2, 0.5 * h);
        sys.field(mode, t + 0.5 * h, tmp, k3);
        stage(tmp, k3, h);
        sys.field(mode, t + h, tmp, k4);
        let sixth = h / 6.0;
        for ((((o, zi), a), (b, c)), d) in out.iter_mut().zip(z).zip(k1.iter()).zip(k2.iter().zip(k3.iter())).zip(k4.iter()) {
            *o = zi + sixth * (a + 2.0 * b + 2.0 * c + d);
        }
    }
}
