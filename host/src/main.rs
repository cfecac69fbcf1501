//! `flowmppi`: the desktop harness. Each subcommand's arguments and behaviour live in the
//! module that owns them; this file only wires them together.

use clap::{Parser, Subcommand};
use flowmppi_host::{anatomy, bench, data, eval, firmware_scenario, plot, report, sweep, train};

#[derive(Parser)]
#[command(name = "flowmppi", version, about = "CFM-MPPI social navigation: train, replay, simulate, evaluate, plot")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Closed-loop evaluation of a planner over many scenarios (CSV + summary line).
    Eval(eval::cli::EvalArgs),
    /// Why a planner collides and why it ends far from the goal: tables of causes.
    Anatomy(anatomy::AnatomyArgs),
    /// Pedestrian datasets: training windows and replay suites.
    #[command(subcommand)]
    Data(data::cli::DataCommand),
    /// Evaluate a grid of planner settings and draw the safety–progress front.
    Sweep(sweep::SweepArgs),
    /// The reproduction matrix (planners × robots × environments) in one command: report.md beside the paper, Fig. 6 and 7.
    Report(report::ReportArgs),
    /// SVG figures of episodes and samples.
    Plot(plot::cli::PlotArgs),
    /// Train a CFM velocity field from a config file.
    Train(train::cli::TrainArgs),
    /// Export a trained checkpoint to the blob format that `models/` ships.
    Export(train::export::ExportArgs),
    /// Quality of a trained model without guidance, on held-out windows.
    ModelCheck(train::check::ModelCheckArgs),
    /// Time one planning step of each planner (the configuration of `--planner-config`: built-in default unless named), on one core.
    Bench(bench::BenchArgs),
    /// Record a few crowd steps as the scenario file the firmware replays (`firmware/scenario.bin`).
    FirmwareScenario(firmware_scenario::FirmwareScenarioArgs),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Eval(a) => eval::cli::run(a),
        Command::Anatomy(a) => anatomy::run(a),
        Command::Data(c) => data::cli::run(c),
        Command::Plot(a) => plot::cli::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Report(a) => report::run(a),
        Command::Train(a) => train::cli::train(a),
        Command::Export(a) => train::export::run(&a),
        Command::ModelCheck(a) => train::check::run(&a),
        Command::Bench(a) => bench::run(a),
        Command::FirmwareScenario(a) => firmware_scenario::run(a),
    }
}
