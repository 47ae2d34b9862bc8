use clap::Parser;

fn main() -> std::process::ExitCode {
    cfbs::campaign::memory::retain_freed_memory();
    cfbs::cli::main(&cfbs::registry::Registry::builtin(), cfbs::cli::Cli::parse())
}
