//! Every model this binary serves: the table handed to the FMI layer (`crate::fmi2_exports!` in
//! lib.rs), found by the GUID the master passes to fmi2Instantiate. One shared library serves
//! all FMUs; each .fmu carries a copy named after its identifier.

use super::declarations::ALL;
use super::flexible_joint::FlexibleJointModel;
use super::flexible_joint_mrac::FlexibleJointMracModel;
use super::pendulum::{MotorPendulumModel, PendulumModel};
use super::ts_fuzzy_mrac::TsFuzzyMracModel;
use crate::engine::model::{Model, ModelSpec};
use crate::fmi::interface::Interface;
use std::sync::OnceLock;

// `GUIDS`: the GUID of each model of `declarations::ALL`, in that order, computed by build.rs.
include!(concat!(env!("OUT_DIR"), "/guids.rs"));

/// The interface of `declarations::ALL[K]`, expanded once.
fn interface<const K: usize>() -> &'static Interface {
    static CELLS: [OnceLock<Interface>; ALL.len()] = [const { OnceLock::new() }; ALL.len()];
    CELLS[K].get_or_init(|| {
        Interface::new(&ALL[K])
            .unwrap_or_else(|e| panic!("declarations (checked by build.rs): {e}"))
    })
}

fn create<M: Model + Default + 'static>() -> Box<dyn Model> {
    Box::new(M::default())
}

const fn spec<const K: usize>(
    interface: &'static (dyn Fn() -> &'static Interface + Sync),
    create: &'static (dyn Fn() -> Box<dyn Model> + Sync),
) -> ModelSpec {
    ModelSpec {
        model_identifier: ALL[K].model_identifier,
        guid: GUIDS[K],
        interface,
        create,
    }
}

/// The shipped models, in the order of `declarations::ALL`.
pub static MODELS: &[ModelSpec] = &[
    spec::<0>(&interface::<0>, &create::<FlexibleJointModel>),
    spec::<1>(&interface::<1>, &create::<TsFuzzyMracModel>),
    spec::<2>(&interface::<2>, &create::<FlexibleJointMracModel>),
    spec::<3>(&interface::<3>, &create::<PendulumModel>),
    spec::<4>(&interface::<4>, &create::<MotorPendulumModel>),
];

/// The shipped model of that identifier.
pub fn by_identifier(model_identifier: &str) -> Option<&'static ModelSpec> {
    MODELS
        .iter()
        .find(|m| m.model_identifier == model_identifier)
}

/// The GUID of a shipped model ("" if there is none of that name).
pub fn guid_of(model_identifier: &str) -> &'static str {
    by_identifier(model_identifier).map_or("", |m| m.guid)
}
