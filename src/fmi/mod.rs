//! The standard-neutral part of the FMI layer, shared by `fmi2` (and a future `fmi3`): the
//! vocabulary, variable declarations, the expanded interface and the log categories.
//! Dependency-free and model-free: `build.rs` includes it to write modelDescription.xml.

pub mod declaration;
pub mod interface;
pub mod log_category;
pub mod vocabulary;
pub mod xml;

pub use declaration::{Base, BoolVar, Decl, IntVar, ModelDecl, Part, RealVar};
pub use interface::{Interface, Variable};
pub use log_category::LogCategory;
pub use vocabulary::{BaseType, Causality, EnumType, Initial, UnitDef, VarType, Variability};
