//! End-to-end test of `slosh paper`: regenerates a reduced report (3 replicates) from
//! scratch into a temporary folder and checks the claim table and every linked figure.

use std::path::Path;
use std::process::Command;

const PNG_SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";

/// The rows of the claim table (the table under "## Claims of the paper beside ours").
fn claim_rows(report: &str) -> Vec<Vec<String>> {
    let start = report
        .find("## Claims of the paper beside ours")
        .expect("the report has a claims section");
    let mut rows = Vec::new();
    let mut in_table = false;
    for line in report[start..].lines().skip(1) {
        let line = line.trim();
        if line.starts_with('|') {
            in_table = true;
            rows.push(
                line.trim_matches('|')
                    .split('|')
                    .map(|c| c.trim().to_owned())
                    .collect(),
            );
        } else if in_table {
            break;
        }
    }
    // Header and separator first.
    assert!(rows.len() > 2, "no claim rows in the table");
    rows.drain(..2);
    rows
}

/// Every `![...](file.png)` link of the report.
fn figure_links(report: &str) -> Vec<String> {
    let mut links = Vec::new();
    let mut rest = report;
    while let Some(i) = rest.find("![") {
        rest = &rest[i + 2..];
        let Some(j) = rest.find("](") else { break };
        let after = &rest[j + 2..];
        let Some(k) = after.find(')') else { break };
        links.push(after[..k].to_owned());
        rest = &after[k..];
    }
    links
}

#[test]
fn reduced_report_is_complete() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("paper");
    let status = Command::new(env!("CARGO_BIN_EXE_slosh"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["paper", "--studies", "studies/paper", "--out"])
        .arg(&out)
        .args(["--replicates", "3"])
        .output()
        .expect("slosh runs");
    assert!(
        status.status.success(),
        "slosh paper failed: {}\n{}",
        String::from_utf8_lossy(&status.stdout),
        String::from_utf8_lossy(&status.stderr)
    );
    let report = std::fs::read_to_string(out.join("REPORT.md")).expect("REPORT.md written");
    assert!(report.contains("slosh paper --studies studies/paper --out"));
    assert!(
        report.contains("--replicates 3"),
        "the report names the override"
    );

    // One row per claim of the paper, every cell filled.
    let rows = claim_rows(&report);
    assert!(
        rows.len() >= 11,
        "expected at least 11 claim rows, got {}",
        rows.len()
    );
    for row in &rows {
        assert_eq!(row.len(), 7, "claim row with {} cells: {row:?}", row.len());
        for cell in row {
            assert!(!cell.is_empty(), "empty cell in claim row {row:?}");
            let non_finite = cell
                .split(|c: char| !c.is_ascii_alphanumeric())
                .any(|w| matches!(w.to_ascii_lowercase().as_str(), "nan" | "inf"));
            assert!(!non_finite, "non-finite value in claim row {row:?}");
        }
        for verdict in &row[5..7] {
            assert!(
                verdict == "agree" || verdict == "disagree",
                "verdict {verdict:?} in {row:?}"
            );
        }
    }
    assert!(
        !report.contains("NaN"),
        "the report contains a NaN somewhere"
    );

    // Every linked figure exists next to the report and is a real PNG.
    let links = figure_links(&report);
    assert!(
        links.len() >= 19,
        "expected the paper's figures, got {links:?}"
    );
    for link in &links {
        assert!(
            !link.contains('/') && link.ends_with(".png"),
            "figure link {link:?} is not a PNG next to the report"
        );
        let path = out.join(link);
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(bytes.starts_with(PNG_SIGNATURE), "{link} is not a PNG");
        assert!(bytes.len() > 10_000, "{link} is only {} bytes", bytes.len());
    }
    for name in [
        "fig5_brake_R500_A_printed.png",
        "fig7_brake_R28.7_B_tenth.png",
        "fig12_winding_cov12.49_B_tenth.png",
        "fig13_cov_A_printed.png",
        "modal_fill.png",
    ] {
        assert!(links.iter().any(|l| l == name), "{name} is not linked");
    }
    // The studies' results are inside the output folder, one folder per study.
    for study in [
        "paper-brake",
        "paper-winding",
        "paper-cov",
        "paper-damping",
        "paper-lagged",
        "paper-modal",
    ] {
        assert!(
            Path::new(&out.join(study).join("summary.parquet")).exists(),
            "{study} has no summary"
        );
    }

    // A second run regenerates from scratch over the old results.
    let again = Command::new(env!("CARGO_BIN_EXE_slosh"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["paper", "--studies", "studies/paper", "--out"])
        .arg(&out)
        .args(["--replicates", "2"])
        .output()
        .expect("slosh runs");
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(report.contains("--replicates 2"));
}

/// The report's lines with what varies from one machine or call to the next masked: the
/// output folder in the command line, the timings and the thread count.
fn masked(report: &str) -> Vec<String> {
    report
        .lines()
        .map(|line| {
            if line.starts_with("Runs took ") {
                return "Runs took <masked>".to_owned();
            }
            if let Some(at) = line.find(" --out ") {
                let rest = &line[at + 7..];
                let end = rest.find('`').unwrap_or(rest.len());
                return format!("{} --out <masked>{}", &line[..at], &rest[end..]);
            }
            // The per-study table's last column is the study's wall time.
            if line.starts_with("| paper-")
                && let Some(cut) = line.trim_end_matches(" |").rfind(" | ")
            {
                return format!("{} | <masked> |", &line[..cut]);
            }
            line.to_owned()
        })
        .collect()
}

/// The committed `results/paper/REPORT.md` is exactly what `slosh paper` writes today, bar
/// the timings: every number and every sentence of it is reproduced by the command.
#[test]
fn committed_report_is_reproduced() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let committed = std::fs::read_to_string(root.join("results/paper/REPORT.md")).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("paper");
    let status = Command::new(env!("CARGO_BIN_EXE_slosh"))
        .current_dir(root)
        .args(["paper", "--studies", "studies/paper", "--out"])
        .arg(&out)
        .output()
        .expect("slosh runs");
    assert!(
        status.status.success(),
        "slosh paper failed: {}",
        String::from_utf8_lossy(&status.stderr)
    );
    let fresh = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    let (a, b) = (masked(&committed), masked(&fresh));
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        assert_eq!(x, y, "line {} of REPORT.md differs", i + 1);
    }
    assert_eq!(
        a.len(),
        b.len(),
        "REPORT.md has a different number of lines"
    );
}
