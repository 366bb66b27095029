//! `cargo xtask contact`: the contact calculator.
//!
//! One JSON object per query in, one JSON object per query out, in order. The queries, their
//! fields and the answers are [`contact_calc`]'s (shared with the Python package); this module
//! adds the command line and the JSON Lines loop. A bad query gets `{"error": "..."}` (in a
//! batch, naming its line; a line that is not UTF-8 is such a query); the exit code is 1 if any
//! query failed. A number that is not finite is an error naming its field.

use std::io::{BufRead, Write};

use anyhow::{anyhow, Context, Result};
use contact_calc::{answer, answer_line, Query, Tables};
use serde_json::json;

#[derive(clap::Args)]
pub struct Args {
    /// Read JSON Lines queries from standard input (one object per line).
    #[arg(long)]
    batch: bool,
    /// Material of body 1: built-in name or TOML path.
    #[arg(long)]
    material: Option<String>,
    /// Contact normal in body 1's crystal frame, "x,y,z".
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    normal: Option<[f64; 3]>,
    /// Polar angles of the normal (rad), instead of --normal.
    #[arg(long, allow_negative_numbers = true)]
    alpha: Option<f64>,
    #[arg(long, allow_negative_numbers = true)]
    beta: Option<f64>,
    /// truncated | adhoc | exact.
    #[arg(long, default_value = "truncated")]
    law: String,
    /// Gap coefficient M (1/m).
    #[arg(long)]
    m: Option<f64>,
    /// Gap coefficient N ≥ M (1/m).
    #[arg(long)]
    n: Option<f64>,
    /// Overlap δ (m).
    #[arg(long)]
    delta: Option<f64>,
    /// Gap x axis in body 1's crystal frame, "x,y,z".
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    gap_x: Option<[f64; 3]>,
    /// Add the stick moduli (tangential_modulus_pa, coupling; truncated law, needs the gap x axis).
    #[arg(long)]
    tangential: bool,
}

pub fn run(args: Args) -> Result<std::process::ExitCode> {
    let mut failed = 0usize;
    let mut tables = Tables::new();
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.batch {
        // Bytes, not `lines()`: a line that is not UTF-8 is an error for that line only.
        let mut input = std::io::stdin().lock();
        let mut buf = Vec::new();
        let mut number = 0usize;
        loop {
            buf.clear();
            if input
                .read_until(b'\n', &mut buf)
                .context("reading standard input")?
                == 0
            {
                break;
            }
            number += 1;
            let bytes = buf.strip_suffix(b"\n").unwrap_or(&buf);
            let bytes = bytes.strip_suffix(b"\r").unwrap_or(bytes);
            let answer = match std::str::from_utf8(bytes) {
                Ok(line) if line.trim().is_empty() => continue,
                Ok(line) => answer_line(line, &mut tables),
                Err(e) => Err(anyhow!(
                    "not valid UTF-8 (byte {} of the line is 0x{:02x})",
                    e.valid_up_to() + 1,
                    bytes[e.valid_up_to()]
                )),
            };
            let answer = answer.unwrap_or_else(|e| {
                failed += 1;
                json!({ "error": format!("line {number}: {e:#}") })
            });
            writeln!(out, "{answer}")?;
        }
    } else {
        let material = args
            .material
            .ok_or_else(|| anyhow!("--material is required without --batch"))?;
        // Straight from the flags: a JSON round trip would turn NaN into null.
        let q = Query {
            material,
            normal: args.normal,
            alpha: args.alpha,
            beta: args.beta,
            law: args.law,
            body2: None,
            m: args.m,
            n: args.n,
            delta: args.delta,
            gap_x: args.gap_x,
            table: None,
            tangential: args.tangential,
        };
        let answer = answer(q, &mut tables).unwrap_or_else(|e| {
            failed += 1;
            json!({ "error": format!("{e:#}") })
        });
        writeln!(out, "{answer}")?;
    }
    Ok(if failed == 0 {
        std::process::ExitCode::SUCCESS
    } else {
        std::process::ExitCode::FAILURE
    })
}
/// Parses "x,y,z" into three numbers.
pub fn parse_vec3(s: &str) -> std::result::Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>().map_err(|e| format!("{t:?}: {e}")))
        .collect::<std::result::Result<_, _>>()?;
    <[f64; 3]>::try_from(v)
        .map_err(|v| format!("expected 3 comma-separated numbers, got {}", v.len()))
}
