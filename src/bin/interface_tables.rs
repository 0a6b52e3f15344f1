//! Prints every FMU's variable table as Markdown: the README's "FMU interfaces" section below
//! its introduction (`tests/readme_tables.rs` checks the README against this output).

use tsfuzzy_fmu::models::documentation;

fn main() {
    print!("{}", documentation::readme_tables());
}
