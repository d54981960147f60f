//! The `slosh` command; see `slosh --help`.
fn main() -> std::process::ExitCode {
    // A closed pipe ends the process quietly, as it does any Unix filter
    // (`slosh show DIR | head`): Rust ignores SIGPIPE, so a print to a closed pipe would
    // panic instead. Stdout carries only reports and tables; results are files, each written
    // atomically, so nothing finished is lost.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of a signal, before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    slosh_runner::cli::main()
}
