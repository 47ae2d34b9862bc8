use clap::Parser;

fn main() -> std::process::ExitCode {
    cfbs::campaign::memory::retain_freed_memory();
    cfbs::cli::main(cfbs::cli::Cli::parse())
}
