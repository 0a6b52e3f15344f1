//! Every model this binary serves, found by the GUID the master passes to fmi2Instantiate.
//! One shared library serves all FMUs; each .fmu carries a copy named after its identifier.

use super::interfaces;
use super::variables::Interface;
use crate::fmi2::model::{Model, ModelSpec};
use std::sync::OnceLock;

include!(concat!(env!("OUT_DIR"), "/guids.rs"));

pub fn guid_of(model_identifier: &str) -> &'static str {
    GUIDS
        .iter()
        .find(|(id, _)| *id == model_identifier)
        .map_or("", |(_, g)| g)
}

fn flexible_joint_interface() -> &'static Interface {
    static I: OnceLock<Interface> = OnceLock::new();
    I.get_or_init(|| interfaces::flexible_joint().0)
}

fn flexible_joint_create() -> Box<dyn Model> {
    Box::new(super::flexible_joint::FlexibleJointModel::new())
}

fn ts_fuzzy_mrac_interface() -> &'static Interface {
    static I: OnceLock<Interface> = OnceLock::new();
    I.get_or_init(|| interfaces::ts_fuzzy_mrac().0)
}

fn ts_fuzzy_mrac_create() -> Box<dyn Model> {
    Box::new(super::ts_fuzzy_mrac::TsFuzzyMracModel::new())
}

fn flexible_joint_mrac_interface() -> &'static Interface {
    static I: OnceLock<Interface> = OnceLock::new();
    I.get_or_init(|| interfaces::flexible_joint_mrac().0)
}

fn flexible_joint_mrac_create() -> Box<dyn Model> {
    Box::new(super::flexible_joint_mrac::FlexibleJointMracModel::new())
}

pub static MODELS: &[ModelSpec] = &[
    ModelSpec {
        model_identifier: "FlexibleJoint",
        interface: flexible_joint_interface,
        create: flexible_joint_create,
    },
    ModelSpec {
        model_identifier: "TsFuzzyMrac",
        interface: ts_fuzzy_mrac_interface,
        create: ts_fuzzy_mrac_create,
    },
    ModelSpec {
        model_identifier: "FlexibleJointMrac",
        interface: flexible_joint_mrac_interface,
        create: flexible_joint_mrac_create,
    },
];

pub fn by_guid(guid: &str) -> Option<&'static ModelSpec> {
    MODELS.iter().find(|m| !guid.is_empty() && m.guid() == guid)
}

pub fn by_identifier(model_identifier: &str) -> Option<&'static ModelSpec> {
    MODELS
        .iter()
        .find(|m| m.model_identifier == model_identifier)
}
