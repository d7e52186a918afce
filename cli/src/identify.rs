//! `rov identify`: added mass and damping from pool-test logs by least
//! squares on the integrated equations of motion (see
//! `amc_rov_coefficients::identify` and docs/identification.md).
//!
//! A log is a CSV file with a header row. Columns: `time` \[s\] and `test`
//! (`surge`, `heave`, `yaw`, `roll_decay`, `pitch_decay`) always; then any
//! of `u1, u2, u3` \[V\], `x, y, z` \[m\], `phi, theta, psi` \[rad\],
//! `u, v, w` \[m/s\], `p, q, r` \[rad/s\]. Each test needs:
//!
//! | test | needs | uses if present (else 0) |
//! |---|---|---|
//! | `surge` | `u1, u2, u` | `u3, phi, theta` |
//! | `heave` | `u3, w` | `u1, u2, phi, theta` |
//! | `yaw` | `u1, u2, r` | `u3, phi, theta` |
//! | `roll_decay` | `phi, p` | `u1, u2, u3, theta` |
//! | `pitch_decay` | `theta, q` | `u1, u2, u3, phi` |
//!
//! Consecutive rows with the same `test` form one run; a row with an empty
//! `test` ends a run (e.g. while the vehicle is handled between two
//! releases) and is skipped. Empty cells are missing values: allowed in a
//! column a run does not use, refused in one it uses. Lines starting with
//! `#` are comments. The voltages of a row are those held until the next row.

use amc_rov_coefficients::identify::{
    identify, parameter_file, report, Channel, Options, Run, TestKind,
};
use amc_rov_iv::variables::Parameters;
use std::collections::{BTreeMap, BTreeSet};
use std::io::Read;
use std::path::PathBuf;

/// Arguments of `rov identify`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Pool-test logs (CSV with columns time, test, u1, u2, u3, x, y, z, phi, theta, psi,
    /// u, v, w, p, q, r; the columns a test does not need may be missing).
    #[arg(required = true, value_name = "LOG.csv")]
    logs: Vec<PathBuf>,
    /// Prior parameter file (TOML, \[parameters\]); keys it lacks take the built-in defaults.
    #[arg(long, value_name = "PATH")]
    prior: Option<PathBuf>,
    /// Write the fitted coefficients (only those) as a parameter file.
    #[arg(long, value_name = "PATH")]
    out: Option<PathBuf>,
    /// Integration window \[s\]; default 0.5 for surge/heave/yaw, 0.25 for the decays.
    #[arg(long, value_name = "SECONDS")]
    window: Option<f64>,
    /// Tests whose inertia is taken from the prior (comma-separated test names).
    #[arg(long, value_name = "TESTS", value_delimiter = ',', value_parser = parse_kind)]
    fix_inertia: Vec<TestKind>,
    /// Tests that also fit their restoring coefficient (heave, roll_decay, pitch_decay).
    #[arg(long, value_name = "TESTS", value_delimiter = ',', value_parser = parse_kind)]
    fit_restoring: Vec<TestKind>,
    /// Do not fit a constant velocity-sensor bias.
    #[arg(long)]
    no_bias: bool,
}

fn kind_names() -> String {
    TestKind::ALL.map(TestKind::name).join(", ")
}

fn parse_kind(s: &str) -> Result<TestKind, String> {
    TestKind::from_name(s).ok_or_else(|| format!("unknown test '{s}' (one of {})", kind_names()))
}

/// The prior: built-in defaults, overridden by the parameter file if given.
fn prior(args: &Args) -> Result<Parameters, String> {
    let mut p = Parameters::default();
    if let Some(path) = &args.prior {
        for (param, value) in amc_rov_iv::parameter_file::load(path)? {
            *p.get_mut(param) = value;
        }
    }
    Ok(p)
}

/// One data row: its line in the file, the test, and the numeric cells by column.
struct Row {
    line: u64,
    test: String,
    time: f64,
    values: BTreeMap<Channel, f64>,
}

/// A cell as a number; empty is missing (NaN).
fn number(cell: &str, origin: &str, line: u64, column: &str) -> Result<f64, String> {
    if cell.is_empty() {
        return Ok(f64::NAN);
    }
    cell.parse::<f64>()
        .map_err(|_| format!("{origin} line {line}: column '{column}' = '{cell}' is not a number"))
}

/// Reads the rows of a log.
fn rows(reader: impl Read, origin: &str, notes: &mut Vec<String>) -> Result<Vec<Row>, String> {
    let mut csv = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(reader);
    let header: Vec<String> = csv
        .headers()
        .map_err(|e| format!("{origin}: {e}"))?
        .iter()
        .map(str::to_string)
        .collect();
    let position = |name: &str| header.iter().position(|h| h == name);
    let time = position("time").ok_or_else(|| format!("{origin}: no 'time' column"))?;
    let test = position("test").ok_or_else(|| format!("{origin}: no 'test' column"))?;
    let mut columns = Vec::new();
    for (i, name) in header.iter().enumerate() {
        match Channel::from_name(name) {
            Some(c) => columns.push((i, c)),
            None if i != time && i != test => {
                notes.push(format!("{origin}: column '{name}' is not used"));
            }
            None => {}
        }
    }
    let mut out = Vec::new();
    for record in csv.records() {
        let record = record.map_err(|e| format!("{origin}: {e}"))?;
        let line = record.position().map_or(0, |p| p.line());
        let cell = |i: usize| record.get(i).unwrap_or("");
        let mut values = BTreeMap::new();
        for &(i, c) in &columns {
            values.insert(c, number(cell(i), origin, line, c.name())?);
        }
        out.push(Row {
            line,
            test: cell(test).to_string(),
            time: number(cell(time), origin, line, "time")?,
            values,
        });
    }
    Ok(out)
}

/// Turns consecutive rows of one test into a run, checking that every
/// column the test uses is complete.
fn run(kind: TestKind, rows: &[Row], origin: &str) -> Result<Run, String> {
    let (first, last) = match (rows.first(), rows.last()) {
        (Some(f), Some(l)) => (f.line, l.line),
        _ => (0, 0),
    };
    let mut channels = BTreeMap::new();
    for &c in kind.required().iter().chain(kind.optional()) {
        let values: Vec<f64> = rows
            .iter()
            .map(|r| r.values.get(&c).copied().unwrap_or(f64::NAN))
            .collect();
        let required = kind.required().contains(&c);
        if !required && values.iter().all(|v| v.is_nan()) {
            continue;
        }
        if let Some(bad) = rows.iter().zip(&values).find(|(_, v)| !v.is_finite()) {
            return Err(format!(
                "{origin} line {}: column '{}' is missing or not a finite number, and a {kind} \
                 test uses it (needs: time, {})",
                bad.0.line,
                c.name(),
                kind.required()
                    .iter()
                    .map(|c| c.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        channels.insert(c, values);
    }
    if let Some(bad) = rows.iter().find(|r| !r.time.is_finite()) {
        return Err(format!("{origin} line {}: time is missing", bad.line));
    }
    Ok(Run {
        kind,
        source: format!("{origin} lines {first}-{last}"),
        time: rows.iter().map(|r| r.time).collect(),
        channels,
    })
}

/// Reads a log into runs: consecutive rows of the same test, split at rows
/// with an empty test.
pub fn read_runs(
    reader: impl Read,
    origin: &str,
    notes: &mut Vec<String>,
) -> Result<Vec<Run>, String> {
    let rows = rows(reader, origin, notes)?;
    let mut runs = Vec::new();
    let mut start = 0;
    while start < rows.len() {
        let test = &rows[start].test;
        let end = rows[start..]
            .iter()
            .position(|r| &r.test != test)
            .map_or(rows.len(), |n| start + n);
        if !test.is_empty() {
            let kind = TestKind::from_name(test).ok_or_else(|| {
                format!(
                    "{origin} line {}: unknown test '{test}' (one of {}, or empty between runs)",
                    rows[start].line,
                    kind_names()
                )
            })?;
            runs.push(run(kind, &rows[start..end], origin)?);
        }
        start = end;
    }
    Ok(runs)
}

/// Runs `rov identify`.
pub fn run_command(args: &Args) -> Result<(), String> {
    let prior = prior(args)?;
    let mut runs = Vec::new();
    let mut notes = Vec::new();
    for path in &args.logs {
        let origin = path.display().to_string();
        let file = std::fs::File::open(path).map_err(|e| format!("cannot read {origin}: {e}"))?;
        runs.extend(read_runs(file, &origin, &mut notes)?);
    }
    for note in &notes {
        eprintln!("note: {note}");
    }
    if runs.is_empty() {
        return Err("the logs hold no test rows".into());
    }
    let options = Options {
        window: args.window,
        fix_inertia: args.fix_inertia.iter().copied().collect::<BTreeSet<_>>(),
        fit_restoring: args.fit_restoring.iter().copied().collect(),
        fit_bias: !args.no_bias,
    };
    let fits = identify(&prior, &runs, &options).map_err(|e| e.to_string())?;
    let counts: BTreeMap<TestKind, usize> = runs.iter().fold(BTreeMap::new(), |mut m, r| {
        *m.entry(r.kind).or_default() += 1;
        m
    });
    let summary: Vec<String> = counts
        .iter()
        .map(|(k, n)| format!("{k}: {n} run{}", if *n == 1 { "" } else { "s" }))
        .collect();
    println!("{}\n", summary.join(", "));
    print!("{}", report(&fits));
    for w in fits.iter().flat_map(|f| &f.warnings) {
        eprintln!("rov identify: warning: {w}");
    }
    if let Some(out) = &args.out {
        let text = parameter_file(&fits);
        std::fs::write(out, &text).map_err(|e| format!("cannot write {}: {e}", out.display()))?;
        let written = amc_rov_iv::parameter_file::parse(&text, "output")?.len();
        println!("\nwrote {written} fitted coefficients to {}", out.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;

    const LOG: &str = "\
# a comment
time,test,u1,u2,u,extra
0.0,surge,0,0,0.0,1
0.05,surge,4,4,0.01,1
0.10,,,,,
0.15,surge,4,4,0.02,1
0.20,roll_decay,,,,1
";

    #[test]
    fn splits_runs_at_test_changes_and_empty_tests() {
        let mut notes = Vec::new();
        let err = read_runs(LOG.as_bytes(), "log.csv", &mut notes).unwrap_err();
        // The roll decay has neither phi nor p.
        assert!(err.contains("line 7") && err.contains("'phi'"), "{err}");
        let text = LOG.replace("0.20,roll_decay,,,,1\n", "");
        let runs = read_runs(text.as_bytes(), "log.csv", &mut notes).unwrap();
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0].time, vec![0.0, 0.05]);
        assert_eq!(runs[0].channels[&Channel::U1], vec![0.0, 4.0]);
        assert_eq!(runs[1].source, "log.csv lines 6-6");
        assert!(!runs[0].channels.contains_key(&Channel::U3));
        assert!(notes.iter().any(|n| n.contains("'extra'")));
    }

    #[test]
    fn refuses_unknown_tests_bad_numbers_and_gaps_in_used_columns() {
        let mut notes = Vec::new();
        let bad = "time,test,u1,u2,u\n0,sway,0,0,0\n";
        let err = read_runs(bad.as_bytes(), "a", &mut notes).unwrap_err();
        assert!(err.contains("unknown test 'sway'"), "{err}");
        let bad = "time,test,u1,u2,u\n0,surge,0,x,0\n";
        let err = read_runs(bad.as_bytes(), "a", &mut notes).unwrap_err();
        assert!(err.contains("line 2: column 'u2' = 'x'"), "{err}");
        let bad = "time,test,u1,u2,u\n0,surge,0,0,0\n0.05,surge,0,0,\n";
        let err = read_runs(bad.as_bytes(), "a", &mut notes).unwrap_err();
        assert!(err.contains("line 3: column 'u'"), "{err}");
        let bad = "test,u\nsurge,0\n";
        assert!(read_runs(bad.as_bytes(), "a", &mut notes).is_err());
    }
}
