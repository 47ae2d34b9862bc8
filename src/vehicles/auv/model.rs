//! A vehicle's parameters as the equations use them: [`AuvParams`] with the reciprocals
//! that (3.13)-(3.18) and the allocation's inverse divide by, derived once.
//!
//! A division costs the machine a dozen products or more, and a field evaluation made
//! about twenty by the same six numbers (the mass, the three inertias, the thrusters'
//! lever arms), in the controller's model and in the plant alike. [`AuvModel`] holds the
//! parameters and their reciprocals together; it is read through `Deref` and changed only
//! by making a new one, so the reciprocals are always those of the parameters it shows.

use crate::vehicles::auv::plant::AuvParams;
use std::ops::Deref;

/// [`AuvParams`] and the reciprocals its equations divide by.
#[derive(Clone, Debug)]
pub struct AuvModel {
    params: AuvParams,
    /// `1/m`.
    pub(crate) inv_m: f64,
    /// `1/Ixx, 1/Iyy, 1/Izz`.
    pub(crate) inv_inertia: [f64; 3],
    /// `1/(Lrx + Lfx)`: the pitch lever between the vertical thrusters.
    pub(crate) inv_pitch_lever: f64,
    /// `1/Lry`: the roll lever of T1, T3.
    pub(crate) inv_lry: f64,
    /// `1/Lby`: the yaw lever of T0, T2.
    pub(crate) inv_lby: f64,
}

impl AuvModel {
    /// `params` with its reciprocals.
    pub fn new(params: AuvParams) -> Self {
        AuvModel {
            inv_m: 1.0 / params.m,
            inv_inertia: [1.0 / params.ixx, 1.0 / params.iyy, 1.0 / params.izz],
            inv_pitch_lever: 1.0 / (params.lrx + params.lfx),
            inv_lry: 1.0 / params.lry,
            inv_lby: 1.0 / params.lby,
            params,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &AuvParams {
        &self.params
    }

    /// The parameters, given back.
    pub fn into_params(self) -> AuvParams {
        self.params
    }
}

impl From<AuvParams> for AuvModel {
    fn from(params: AuvParams) -> Self {
        AuvModel::new(params)
    }
}

impl Deref for AuvModel {
    type Target = AuvParams;

    fn deref(&self) -> &AuvParams {
        &self.params
    }
}

/// Two models are equal when their parameters are: the reciprocals follow from them.
impl PartialEq for AuvModel {
    fn eq(&self, other: &Self) -> bool {
        self.params == other.params
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reciprocals_are_those_of_the_parameters_it_holds() {
        let scn = crate::scenario::load(std::path::Path::new("scenarios/auv_triangle.toml")).expect("reads");
        let a = scn
            .get::<crate::vehicles::auv::scenario::AuvScenario>()
            .expect("an AUV")
            .mission
            .system
            .plant
            .params
            .params()
            .clone();
        for f in [0.5, 1.0, 1.7] {
            let m = AuvModel::new(AuvParams {
                m: a.m * f,
                ixx: a.ixx * f,
                izz: a.izz / f,
                lfx: a.lfx * f,
                lby: a.lby / f,
                ..a.scaled(f)
            });
            let p = m.params();
            assert_eq!(m.inv_m, 1.0 / p.m);
            assert_eq!(m.inv_inertia, [1.0 / p.ixx, 1.0 / p.iyy, 1.0 / p.izz]);
            assert_eq!(m.inv_pitch_lever, 1.0 / (p.lrx + p.lfx));
            assert_eq!((m.inv_lry, m.inv_lby), (1.0 / p.lry, 1.0 / p.lby));
            assert_eq!(&AuvModel::from(p.clone()), &m);
            assert_eq!(m.clone().into_params(), *p);
        }
    }
}
