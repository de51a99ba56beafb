//! One module per subcommand.

pub mod critical;
pub mod eigen;
pub mod follow;
pub mod hopf;
pub mod lyapunov;
pub mod params;
pub mod reproduce;
pub mod return_map;
pub mod section;
pub mod simulate;
pub mod sweep;
pub mod symbolic;

/// Prints `value` as pretty JSON on stdout.
pub fn print_json<T: serde::Serialize>(value: &T) -> anyhow::Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

/// The command line as a user would type it: `hunting` and the arguments (not the path of
/// the executable), for provenance records and generated documents.
pub fn command_line() -> String {
    std::iter::once("hunting".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ")
}
