//! Yaw control of the land vehicle (sec. 1.2.1): conventional backstepping (1.7)-(1.16)
//! with analytic command derivatives, and its command-filtered version (1.17)-(1.27).

use crate::filter::CommandFilter;
use crate::poly::Poly;
use crate::real::Real;

/// Gains of the yaw controller, shared by the BS and the CFBS versions.
#[derive(Clone, Debug, PartialEq)]
pub struct YawGains {
    /// `K_psi`.
    pub k_psi: f64,
    /// `K_r`.
    pub k_r: f64,
    /// `K_r^i`.
    pub ki_r: f64,
    /// `p_2r` of `P_r = diag(K_r^i p_2r, p_2r)` (Appendix C).
    pub p2r: f64,
    /// CFBS only: the filter for `psi_c` and the filter for `r_c`.
    pub filter: CommandFilter,
}

impl YawGains {
    /// Checks every gain is finite and positive.
    pub fn validate(&self) -> Result<(), GainError> {
        positive_gain("k_psi", self.k_psi)?;
        positive_gain("k_r", self.k_r)?;
        positive_gain("ki_r", self.ki_r)?;
        positive_gain("p2r", self.p2r)
    }
}

/// Commands, control and controller-state derivatives of one evaluation.
#[derive(Clone, Copy, Debug)]
pub struct YawOutput<T> {
    /// Moment `tau`.
    pub tau: T,
    /// `r_c^o`.
    pub r_c_o: T,
    /// `e_r'`.
    pub d_e: T,
    /// CFBS filter derivatives `(psi_c', psi_c'')`, `(r_c', r_c'')` and `xi_psi'`.
    pub d_filters: [T; 5],
}

/// The CFBS controller's filter and compensation states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CfbsState<T> {
    /// `(psi_c, psi_c')`.
    pub psi_c: (T, T),
    /// `(r_c, r_c')`.
    pub r_c: (T, T),
    /// `xi_psi` (1.22).
    pub xi_psi: T,
}

/// The yaw controller's model of `f(u, r)`, its gains and the fault switch.
#[derive(Clone, Debug, PartialEq)]
pub struct YawController {
    /// The controller's model of `f`, a polynomial in `r`.
    pub f: Poly,
    /// Gains.
    pub gains: YawGains,
    /// Fault `drop-backstepping`: leave `r_bs` out of (1.10)/(1.19).
    pub drop_backstepping: bool,
}

impl YawController {
    /// Conventional BS (1.7), (1.10), (1.15) with the command's value and first two
    /// derivatives `psi_o = [psi_c^o, psi_c^o', psi_c^o'']`.
    pub fn backstepping<T: Real>(&self, psi: T, r: T, e_r: T, psi_o: [T; 3]) -> YawOutput<T> {
        let g = &self.gains;
        let psi_t = psi - psi_o[0];
        let r_c_o = -T::c(g.k_psi) * psi_t + psi_o[1]; // (1.7)
        let r_t = r - r_c_o;
        let r_c_o_dot = -T::c(g.k_psi) * (r - psi_o[1]) + psi_o[2];
        let r_bs = self.backstep(psi_t);
        let tau = -self.f.eval(&[r]) - T::c(g.k_r) * r_t - T::c(g.ki_r) * e_r + r_c_o_dot - r_bs; // (1.10)
        YawOutput {
            tau,
            r_c_o,
            d_e: r_t,
            d_filters: [T::zero(); 5],
        }
    }

    /// CFBS (1.18), (1.19), (1.22) with filter and compensation states `s` and raw command
    /// `psi_c_o`.
    pub fn cfbs<T: Real>(&self, psi: T, r: T, e_r: T, s: &CfbsState<T>, psi_c_o: T) -> YawOutput<T> {
        let CfbsState { psi_c, r_c, xi_psi } = *s;
        let g = &self.gains;
        let psi_b = psi - psi_c.0;
        let r_c_o = -T::c(g.k_psi) * psi_b + psi_c.1; // (1.18)
        let r_b = r - r_c.0;
        let nu_psi = psi_b - xi_psi; // (1.20)
        let tau = -self.f.eval(&[r]) - T::c(g.k_r) * r_b - T::c(g.ki_r) * e_r + r_c.1 - self.backstep(nu_psi); // (1.19)
        let (d_psi_c, dd_psi_c) = g.filter.derivative(psi_c.0, psi_c.1, psi_c_o);
        let (d_r_c, dd_r_c) = g.filter.derivative(r_c.0, r_c.1, r_c_o);
        let d_xi = -T::c(g.k_psi) * xi_psi + (r_c.0 - r_c_o); // (1.22), xi_r = 0 (1.23)
        YawOutput {
            tau,
            r_c_o,
            d_e: r_b,
            d_filters: [d_psi_c, dd_psi_c, d_r_c, dd_r_c, d_xi],
        }
    }

    /// `r_bs = nu_psi / p2r` (1.15 / step 4 of the CFBS derivation), or 0 under the fault.
    fn backstep<T: Real>(&self, nu_psi: T) -> T {
        if self.drop_backstepping {
            T::zero()
        } else {
            nu_psi / T::c(self.gains.p2r)
        }
    }

    /// `V = 1/2 nu_psi^2 + 1/2 (K_r^i p2r e_r^2 + p2r nu_r^2)` and
    /// `W = K_psi nu_psi^2 + K_r p2r nu_r^2` (1.16), for either version (BS: `nu = tilde`).
    pub fn lyapunov_and_decrease<T: Real>(&self, nu_psi: T, nu_r: T, e_r: T) -> (T, T) {
        let g = &self.gains;
        let v = T::c(0.5) * (nu_psi * nu_psi + T::c(g.ki_r) * T::c(g.p2r) * e_r * e_r + T::c(g.p2r) * nu_r * nu_r);
        let w = T::c(g.k_psi) * nu_psi * nu_psi + T::c(g.k_r) * T::c(g.p2r) * nu_r * nu_r;
        (v, w)
    }
}

/// A gain that failed validation: which one and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {reason}")]
pub struct GainError {
    /// Dotted path of the gain, e.g. `b1.k1`.
    pub field: String,
    /// What is wrong with it.
    pub reason: String,
}

/// Checks that `value` is finite and > 0; `field` names it in the error.
pub fn positive_gain(field: &str, value: f64) -> Result<(), GainError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(GainError {
            field: field.to_string(),
            reason: format!("must be a finite number > 0, got {value}"),
        })
    }
}
