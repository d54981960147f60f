//! The `slosh` command; see `slosh --help`.
fn main() -> std::process::ExitCode {
    slosh_runner::cli::main()
}
