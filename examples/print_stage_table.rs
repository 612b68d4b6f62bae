//! Prints the solver's stage table as markdown (ARCHITECTURE.md holds it):
//! `cargo run --release --example print_stage_table`.

fn main() {
    print!("{}", braidworm::stages::markdown_table());
}
