//! The navigation system in the loop ([`crate::system::Sampler`]): at every accepted
//! integration step it walks the IMU's true biases, propagates the filter with the IMU's
//! output over the step, corrects it with each aiding sensor whose sample is due (a
//! 3-sigma-equivalent chi-square gate on each innovation), and writes the navigation block
//! ([`super::columns`]) the controller and the checks read.

use super::columns as col;
use super::config::NavigationConfig;
use super::eskf::{Covariance, Eskf, Nominal, DBA, DBG, DP, DTH, DV};
use super::imu::{ImuSample, ImuTruth};
use super::sensor::{Aiding, SensorId};
use super::truth::{Scene, Truth};
use crate::seeded::gaussian;
use crate::system::{ClosedLoop, Sampler};
use nalgebra::{UnitQuaternion, Vector3};
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

/// Probability mass inside the innovation gate: that of +-3 sigma in one dimension.
pub const GATE_PROBABILITY: f64 = 0.9973;

/// A closed loop with navigation in the loop: where its navigation block is, the sensor
/// suite, the scene the range sensors see, and the truth the sensors sense.
pub trait Navigated: ClosedLoop + Sized {
    /// The navigation system, if the loop has one.
    fn navigation(&self) -> Option<&NavigationConfig>;
    /// Offset of the navigation block in the state vector.
    fn navigation_block(&self) -> usize;
    /// The IMU's sample period (s): the integration step.
    fn imu_period(&self) -> f64;
    /// The surfaces the DVL and the LBL paths meet.
    fn scene(&self) -> &dyn Scene;
    /// The true motion at `z`.
    fn truth(&self, mode: &Self::Mode, t: f64, z: &[f64]) -> Truth;
    /// The true values of the 12 quantities the controller reads
    /// ([`col::QUANTITIES`]; body velocity as the controller's model takes it).
    fn controller_truth(&self, z: &[f64]) -> [f64; 12];
}

/// The navigation system's discrete state.
#[derive(Debug)]
pub struct Navigator {
    cfg: NavigationConfig,
    sensors: Vec<Box<dyn Aiding>>,
    filter: Option<Eskf>,
    imu: ImuTruth,
    /// The IMU's noise-free output where the step being integrated started
    /// ([`Sampler::starts_step`]): the trapezoid's first end.
    ideal: Option<ImuSample>,
    /// Its last output (what the filter propagated with, and the rate the controller reads).
    held: Option<ImuSample>,
    /// Half the noise-free rate's change over the last step: the held rate is the step's
    /// mean, the truth it is compared with the step's end, so the controller's rate lags by
    /// this much (rad/s).
    lag: Vector3<f64>,
    t_prev: f64,
    k: i64,
    last_epoch: [i64; 4],
    nis: [[f64; 4]; 4],
    gates: Vec<f64>,
    dropout_z: [f64; 4],
    /// Last sample epoch of the altimeters and of the DVL's ranges.
    range_epoch: [i64; 2],
    /// The held ranges ([`col::RANGES`]).
    ranges: [f64; 7],
}

impl Navigator {
    /// The IMU's noise-free output where the step being integrated started, and the IMU
    /// (for the vehicles' tests of the step's start).
    #[cfg(test)]
    pub(crate) fn step_start(&self) -> (Option<ImuSample>, &ImuTruth) {
        (self.ideal, &self.imu)
    }

    /// A navigator for `cfg` (already validated).
    pub fn new(cfg: &NavigationConfig) -> Self {
        let mut sensors: Vec<Box<dyn Aiding>> = vec![Box::new(cfg.pressure), Box::new(cfg.attitude), Box::new(cfg.dvl)];
        if let Some(l) = &cfg.lbl {
            sensors.push(Box::new(l.clone()));
        }
        let normal = Normal::standard();
        let mut dropout_z = [f64::NEG_INFINITY; 4];
        for s in &sensors {
            if s.dropout() > 0.0 {
                dropout_z[s.id() as usize] = normal.inverse_cdf(s.dropout());
            }
        }
        let gates = (1..=20)
            .map(|m| ChiSquared::new(m as f64).map_or(f64::INFINITY, |c| c.inverse_cdf(GATE_PROBABILITY)))
            .collect();
        Navigator {
            cfg: cfg.clone(),
            sensors,
            filter: None,
            imu: ImuTruth::new(&cfg.imu, cfg.seed),
            ideal: None,
            held: None,
            lag: Vector3::zeros(),
            t_prev: 0.0,
            k: 0,
            last_epoch: [-1; 4],
            nis: [[0.0; 4]; 4],
            gates,
            dropout_z,
            range_epoch: [-1; 2],
            ranges: [super::ranges::NO_RETURN; 7],
        }
    }

    /// The filter at the start: the truth plus an error drawn from the initial standard
    /// deviations (biases estimated 0, their spread that of the IMU's biases), and the
    /// covariance made of the same standard deviations.
    fn start(&self, truth: &Truth) -> Eskf {
        let c = &self.cfg;
        let g = |j: u64| gaussian(c.seed, -2, 2000 + j);
        let v3 = |o: u64, s: f64| Vector3::new(g(o), g(o + 1), g(o + 2)) * s;
        let dth = v3(6, c.initial.attitude.to_radians());
        let x = Nominal {
            p: truth.p + v3(0, c.initial.position),
            v: truth.v + v3(3, c.initial.velocity),
            q: truth.q * UnitQuaternion::from_scaled_axis(-dth),
            ba: Vector3::zeros(),
            bg: Vector3::zeros(),
        };
        let mut imu = c.imu.model();
        let mut gyro_bias = c.imu.gyro_bias.to_radians();
        if c.ignores_gyro_bias {
            // 1e-4 of the spread, not 0: the covariance stays positive definite, so the
            // fault shows as overconfidence the checks measure, not as a failed Cholesky
            gyro_bias *= 1e-4;
            imu.gyro_walk = 0.0;
        }
        let mut p = Covariance::zeros();
        for (block, sd) in [
            (DP, c.initial.position),
            (DV, c.initial.velocity),
            (DTH, c.initial.attitude.to_radians()),
            (DBA, c.imu.accel_bias),
            (DBG, gyro_bias),
        ] {
            for i in 0..3 {
                p[(block + i, block + i)] = sd * sd;
            }
        }
        Eskf { x, p, imu }
    }

    fn aid(&mut self, filter: &mut Eskf, truth: &Truth, scene: &dyn Scene, t: f64) {
        for s in &self.sensors {
            let id = s.id() as usize;
            let epoch = (t / s.period() + 1e-9).floor() as i64;
            if epoch <= self.last_epoch[id] {
                continue;
            }
            self.last_epoch[id] = epoch;
            let channel = 3000 + 100 * id as u64;
            if gaussian(self.cfg.seed, epoch, channel) < self.dropout_z[id] {
                continue;
            }
            let mut j = 0;
            let mut noise = || {
                j += 1;
                gaussian(self.cfg.seed, epoch, channel + j)
            };
            let Some(reading) = s.measure(truth, scene, &mut noise) else {
                continue;
            };
            let lin = s.linearize(&filter.x, &reading);
            let gate = self.gates.get(lin.residual.len() - 1).copied().unwrap_or(f64::INFINITY);
            let n = &mut self.nis[id];
            match filter.correct(&lin.residual, &lin.jacobian, &lin.noise, gate) {
                Some(inn) => {
                    n[0] = inn.nis;
                    n[1] = inn.dof as f64;
                    n[2] += 1.0;
                    n[3] += if inn.accepted { 0.0 } else { 1.0 };
                }
                // an innovation covariance that is not positive definite: the filter's
                // covariance is broken, and the NIS test must see it
                None => {
                    n[0] = f64::MAX;
                    n[1] = lin.residual.len() as f64;
                    n[2] += 1.0;
                    n[3] += 1.0;
                }
            }
        }
    }

    /// Samples the altimeters and the DVL beams' ranges whose epoch is due.
    fn sample_ranges(&mut self, truth: &Truth, scene: &dyn Scene, t: f64) {
        let c = &self.cfg;
        let r = truth.q.to_rotation_matrix().into_inner();
        let arrays = [
            (c.altimeters.rate, c.altimeters.sigma, c.altimeters.max_range, true, 0),
            (c.dvl.rate, c.dvl.range_sigma, c.dvl.max_range, false, 3),
        ];
        for (a, (rate, sigma, max, above, first)) in arrays.into_iter().enumerate() {
            let epoch = (t * rate + 1e-9).floor() as i64;
            if epoch <= self.range_epoch[a] {
                continue;
            }
            self.range_epoch[a] = epoch;
            for (k, (mount, dir)) in super::ranges::rays(&c.altimeters, &c.dvl, above).into_iter().enumerate() {
                let origin = truth.p + r * mount;
                let noise = sigma * gaussian(c.seed, epoch, 5000 + 10 * a as u64 + k as u64);
                self.ranges[first + k] = scene
                    .ray(&origin, &(r * dir), max)
                    .map_or(super::ranges::NO_RETURN, |h| (h.range + noise).max(0.0));
            }
        }
    }

    fn write<S: Navigated>(&self, sys: &S, filter: &Eskf, truth: &Truth, z: &mut [f64]) {
        let b = sys.navigation_block();
        let x = &filter.x;
        let att = Truth::euler(&x.q);
        let rt = x.q.to_rotation_matrix().into_inner().transpose();
        let vb = rt * x.v;
        let held = self.held.map_or(truth.omega, |h| h.rate);
        let rate = held - x.bg;
        let est = [
            x.p.x, x.p.y, x.p.z, att[0], att[1], att[2], vb.x, vb.y, vb.z, rate.x, rate.y, rate.z,
        ];
        let tru = sys.controller_truth(z);
        for i in 0..12 {
            let e = est[i] - tru[i];
            z[b + col::ERR + i] = if (3..6).contains(&i) { super::attitude::wrap(e) } else { e };
        }
        let p = &filter.p;
        let sd = |i: usize| p[(i, i)].max(0.0).sqrt();
        let t = super::attitude::euler_rate_matrix(att);
        let patt = t * p.fixed_view::<3, 3>(DTH, DTH) * t.transpose();
        let pv = rt * p.fixed_view::<3, 3>(DV, DV) * rt.transpose();
        let gyro_sample = filter.imu.gyro_noise / sys.imu_period().sqrt();
        for i in 0..3 {
            z[b + col::SIGMA + i] = sd(DP + i);
            z[b + col::SIGMA + 3 + i] = patt[(i, i)].max(0.0).sqrt();
            z[b + col::SIGMA + 6 + i] = pv[(i, i)].max(0.0).sqrt();
            // the rate the controller reads: the filter's bias, the gyro's sample noise and
            // the step mean's lag behind the step's end
            z[b + col::SIGMA + 9 + i] = (p[(DBG + i, DBG + i)].max(0.0) + gyro_sample * gyro_sample + self.lag[i] * self.lag[i]).sqrt();
        }
        let state = truth.state(self.imu.ba, self.imu.bg);
        z[b + col::NEES] = filter.nees(&state).filter(|v| v.is_finite()).unwrap_or(f64::MAX);
        for s in SensorId::ALL {
            let o = b + col::sensor(s);
            z[o..o + col::PER_SENSOR].copy_from_slice(&self.nis[s as usize]);
        }
        for i in 0..3 {
            z[b + col::BIAS_HAT + i] = x.ba[i];
            z[b + col::BIAS_HAT + 3 + i] = x.bg[i];
            z[b + col::BIAS + i] = self.imu.ba[i];
            z[b + col::BIAS + 3 + i] = self.imu.bg[i];
            z[b + col::BIAS_SIGMA + i] = sd(DBA + i);
            z[b + col::BIAS_SIGMA + 3 + i] = sd(DBG + i);
        }
        z[b + col::RANGES..b + col::RANGES + 7].copy_from_slice(&self.ranges);
    }
}

impl<S: Navigated> Sampler<S> for Navigator {
    fn sample(&mut self, sys: &S, mode: &S::Mode, t: f64, z: &mut [f64]) {
        let truth = sys.truth(mode, t, z);
        let mut filter = match self.filter.take() {
            None => {
                let ideal = self.imu.ideal(&truth);
                self.held = Some(self.imu.output(&ideal, &ideal, self.k, sys.imu_period()));
                self.start(&truth)
            }
            Some(mut f) => {
                let h = t - self.t_prev;
                if h > 0.0 {
                    self.k += 1;
                    self.imu.walk(self.k, h);
                    let ideal = self.imu.ideal(&truth);
                    let out = self
                        .imu
                        .output(self.ideal.as_ref().unwrap_or(&ideal), &ideal, self.k, sys.imu_period());
                    f.predict(&out.force, &out.rate, h);
                    self.lag = 0.5 * (ideal.rate - self.ideal.as_ref().unwrap_or(&ideal).rate);
                    self.held = Some(out);
                }
                f
            }
        };
        self.aid(&mut filter, &truth, sys.scene(), t);
        self.sample_ranges(&truth, sys.scene(), t);
        self.t_prev = t;
        self.write(sys, &filter, &truth, z);
        self.filter = Some(filter);
    }

    /// The motion's start for the IMU's mean over the step: the acceleration the plant has
    /// from `z` on, after this sample's estimate (and any reset) changed the thrust. The
    /// truth [`Sampler::sample`] saw at the same `t` is the acceleration before that change,
    /// the end of the step before.
    fn starts_step(&mut self, sys: &S, mode: &S::Mode, t: f64, z: &[f64]) {
        self.ideal = Some(self.imu.ideal(&sys.truth(mode, t, z)));
    }
}
