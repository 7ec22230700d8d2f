//! The `sinew` command-line tool. Work in progress.

fn main() {
    println!("sinew {}", env!("CARGO_PKG_VERSION"));
}
