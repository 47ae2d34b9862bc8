//! The error-state Kalman filter of sec. 3.3.2: a nominal state propagated by strapdown
//! IMU mechanization, and a 15-state error `[dp, dv, dtheta, dba, dbg]` whose covariance is
//! propagated with it and corrected by each aiding measurement as it arrives.
//!
//! Attitude is a unit quaternion (body to NED); its error is a rotation vector in the body
//! frame, `q = q_hat (x) Exp(dtheta)` (Sola 2017, "Quaternion kinematics for the
//! error-state Kalman filter", sec. 5 and 7, local angular error). Why a quaternion and a
//! local error: the nominal attitude has no singularity at +-90 deg pitch (the AUV's Euler
//! angles do), and the error stays small and 3-dimensional, so the covariance is never
//! singular from a unit-norm constraint. The equations are restated in
//! `docs/NAVIGATION.md`.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn, Matrix3, OMatrix, SMatrix, SVector, UnitQuaternion, Vector3, U15};

/// Error-state dimension.
pub const N: usize = 15;
/// Offsets of the error-state blocks.
pub const DP: usize = 0;
/// Velocity error.
pub const DV: usize = 3;
/// Attitude error (body-frame rotation vector).
pub const DTH: usize = 6;
/// Accelerometer bias error.
pub const DBA: usize = 9;
/// Gyro bias error.
pub const DBG: usize = 12;

/// The error-state covariance.
pub type Covariance = SMatrix<f64, N, N>;
/// An error state.
pub type ErrorState = SVector<f64, N>;
/// A measurement Jacobian (rows: measurement components).
pub type Jacobian = OMatrix<f64, Dyn, U15>;

/// Standard gravity (m/s^2), along NED down.
pub const GRAVITY: f64 = 9.81;

/// The nominal navigation state.
#[derive(Clone, Debug, PartialEq)]
pub struct Nominal {
    /// Position (NED, m).
    pub p: Vector3<f64>,
    /// Velocity over ground (NED, m/s).
    pub v: Vector3<f64>,
    /// Attitude, body to NED.
    pub q: UnitQuaternion<f64>,
    /// Accelerometer bias (m/s^2).
    pub ba: Vector3<f64>,
    /// Gyro bias (rad/s).
    pub bg: Vector3<f64>,
}

/// The IMU error model the filter assumes: white-noise densities and bias random walks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuModel {
    /// Accelerometer noise density (m/s^2/sqrt(Hz)).
    pub accel_noise: f64,
    /// Gyro noise density (rad/s/sqrt(Hz)).
    pub gyro_noise: f64,
    /// Accelerometer bias random walk (m/s^2/sqrt(s)).
    pub accel_walk: f64,
    /// Gyro bias random walk (rad/s/sqrt(s)).
    pub gyro_walk: f64,
}

/// The outcome of one correction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Innovation {
    /// Normalized innovation squared `y^T S^-1 y`.
    pub nis: f64,
    /// Its degrees of freedom (the measurement's dimension).
    pub dof: usize,
    /// Whether it passed the gate and corrected the state.
    pub accepted: bool,
}

/// The filter.
#[derive(Clone, Debug, PartialEq)]
pub struct Eskf {
    /// The nominal state.
    pub x: Nominal,
    /// The error-state covariance.
    pub p: Covariance,
    /// The IMU model.
    pub imu: ImuModel,
}

/// `[a]x`, the cross-product matrix.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

impl Eskf {
    /// Propagates over `h` s with the IMU's specific force `f` (m/s^2) and rate `w`
    /// (rad/s), both as measured and held over the interval:
    /// `p += v h + a h^2/2`, `v += a h`, `a = R (f - ba) + g`; `q = q (x) Exp((w - bg) h)`;
    /// `P = F P F^T + Q` with `F = I + A h`, `A` the error dynamics of Sola (2017) eq. 237.
    pub fn predict(&mut self, f: &Vector3<f64>, w: &Vector3<f64>, h: f64) {
        let r = self.x.q.to_rotation_matrix().into_inner();
        let fb = f - self.x.ba;
        let wb = w - self.x.bg;
        let a = r * fb + Vector3::new(0.0, 0.0, GRAVITY);
        self.x.p += self.x.v * h + 0.5 * a * h * h;
        self.x.v += a * h;
        self.x.q *= UnitQuaternion::from_scaled_axis(wb * h);
        let mut fx = Covariance::identity();
        fx.fixed_view_mut::<3, 3>(DP, DV).copy_from(&(Matrix3::identity() * h));
        fx.fixed_view_mut::<3, 3>(DV, DTH).copy_from(&(-r * skew(&fb) * h));
        fx.fixed_view_mut::<3, 3>(DV, DBA).copy_from(&(-r * h));
        let turn = UnitQuaternion::from_scaled_axis(wb * h).to_rotation_matrix().into_inner();
        fx.fixed_view_mut::<3, 3>(DTH, DTH).copy_from(&turn.transpose());
        fx.fixed_view_mut::<3, 3>(DTH, DBG).copy_from(&(-Matrix3::identity() * h));
        let mut q = Covariance::zeros();
        let m = &self.imu;
        for (block, var) in [
            (DV, m.accel_noise.powi(2) * h),
            (DTH, m.gyro_noise.powi(2) * h),
            (DBA, m.accel_walk.powi(2) * h),
            (DBG, m.gyro_walk.powi(2) * h),
        ] {
            for i in 0..3 {
                q[(block + i, block + i)] = var;
            }
        }
        self.p = fx * self.p * fx.transpose() + q;
        self.symmetrize();
    }

    /// Corrects with residual `y = z - h(x_hat)`, Jacobian `hx` (of `h` in the error
    /// state) and noise covariance `r`. The innovation is gated: above `gate` (a
    /// chi-square quantile of its dimension) it is not applied. Joseph-form update, the
    /// error injected into the nominal state, and the covariance reset of Sola (2017)
    /// eq. 287 (`G = I - [dtheta/2]x` on the attitude block). `None` when the innovation
    /// covariance is not positive definite.
    pub fn correct(&mut self, y: &DVector<f64>, hx: &Jacobian, r: &DMatrix<f64>, gate: f64) -> Option<Innovation> {
        let pht = self.p * hx.transpose();
        let s = hx * &pht + r;
        let chol = Cholesky::new(s)?;
        let nis = y.dot(&chol.solve(y));
        let dof = y.len();
        // a NaN innovation is not inside the gate either
        if nis.is_nan() || nis > gate {
            return Some(Innovation { nis, dof, accepted: false });
        }
        let k = chol.solve(&pht.transpose()).transpose();
        let dx: ErrorState = &k * y;
        let ikh = Covariance::identity() - &k * hx;
        self.p = ikh * self.p * ikh.transpose() + &k * r * k.transpose();
        self.inject(&dx);
        Some(Innovation { nis, dof, accepted: true })
    }

    fn inject(&mut self, dx: &ErrorState) {
        let dth = Vector3::new(dx[DTH], dx[DTH + 1], dx[DTH + 2]);
        self.x.p += Vector3::new(dx[DP], dx[DP + 1], dx[DP + 2]);
        self.x.v += Vector3::new(dx[DV], dx[DV + 1], dx[DV + 2]);
        self.x.q *= UnitQuaternion::from_scaled_axis(dth);
        self.x.ba += Vector3::new(dx[DBA], dx[DBA + 1], dx[DBA + 2]);
        self.x.bg += Vector3::new(dx[DBG], dx[DBG + 1], dx[DBG + 2]);
        let mut g = Covariance::identity();
        g.fixed_view_mut::<3, 3>(DTH, DTH)
            .copy_from(&(Matrix3::identity() - skew(&(0.5 * dth))));
        self.p = g * self.p * g.transpose();
        self.symmetrize();
    }

    fn symmetrize(&mut self) {
        self.p = 0.5 * (self.p + self.p.transpose());
    }

    /// The error of this estimate against `truth`: `[p - p_hat, v - v_hat,
    /// Log(q_hat^-1 q), ba - ba_hat, bg - bg_hat]`.
    pub fn error(&self, truth: &Nominal) -> ErrorState {
        let dq = self.x.q.inverse() * truth.q;
        let dth = dq.scaled_axis();
        let mut e = ErrorState::zeros();
        for i in 0..3 {
            e[DP + i] = truth.p[i] - self.x.p[i];
            e[DV + i] = truth.v[i] - self.x.v[i];
            e[DTH + i] = dth[i];
            e[DBA + i] = truth.ba[i] - self.x.ba[i];
            e[DBG + i] = truth.bg[i] - self.x.bg[i];
        }
        e
    }

    /// Normalized estimation error squared `e^T P^-1 e` of `truth` (Bar-Shalom's NEES);
    /// `None` when `P` is not positive definite.
    pub fn nees(&self, truth: &Nominal) -> Option<f64> {
        let e = self.error(truth);
        let chol = Cholesky::new(self.p)?;
        Some(e.dot(&chol.solve(&e)))
    }
}
