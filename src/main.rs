use clap::Parser;

fn main() -> std::process::ExitCode {
    cfbs::cli::main(cfbs::cli::Cli::parse())
}
