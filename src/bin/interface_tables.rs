//! Prints every FMU's variable table as Markdown: the tables of `docs/interfaces.md` below
//! its introduction (`tests/interface_contract.rs` checks that file against this output).

use tsfuzzy_fmu::models::documentation;

fn main() {
    print!("{}", documentation::readme_tables());
}
