fn main() -> std::process::ExitCode {
    magic::cli::main()
}
