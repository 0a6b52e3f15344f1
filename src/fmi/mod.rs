//! The standard-neutral description of an FMU's interface, shared by `engine`, `fmi2` and
//! `fmi3`: the vocabulary, variable declarations, the expanded interface, the log categories and
//! the XML schema elements both standards share. Model-free and needing only `serde`:
//! `build.rs` includes it to write modelDescription.xml.

pub mod declaration;
pub mod interface;
pub mod log_category;
pub mod schema;
pub mod vocabulary;

pub use declaration::{Base, BoolVar, Decl, IntVar, ModelDecl, Part, RealVar};
pub use interface::{Interface, Variable};
pub use log_category::LogCategory;
pub use vocabulary::{BaseType, Causality, EnumType, Initial, UnitDef, VarType, Variability};
