//! `rdw`: the command line with the default registry (see the library, `rdw::run`).

fn main() -> std::process::ExitCode {
    rdw::run(rdw::default_registry())
}
