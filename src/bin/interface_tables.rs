//! Prints every FMU's variable table as Markdown (the README's interface section).

use tsfuzzy_fmu::models::{documentation, interfaces};

fn main() {
    for iface in interfaces::all() {
        println!(
            "#### {}\n\n{}\n{}",
            iface.model_identifier,
            iface.description,
            documentation::markdown_table(&iface)
        );
    }
}
