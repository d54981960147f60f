//! The parts' round trip, their columns and their atomic writes.

use super::fixtures::*;
use super::*;
use polars::prelude::{DataType, ParquetReader, SerReader};

#[test]
fn part_round_trip_keeps_nulls_and_schema() {
    let tmp = tempfile::tempdir().unwrap();
    let data = dataset();
    write_chunks(tmp.path(), &[(0, &data[..])]);
    let df = read_runs(tmp.path()).unwrap();
    assert_eq!(df.height(), data.len());

    let names: Vec<&str> = df.get_column_names().iter().map(|s| s.as_str()).collect();
    let mut expected = vec![
        "run",
        "cell",
        "replicate",
        "seed",
        "tank.fill",
        "maneuver.speed_cov",
    ];
    expected.extend(METRIC_COLUMNS);
    expected.push("status");
    assert_eq!(names, expected);

    // Run 2 failed: every metric is null, not NaN; status holds the message.
    for m in METRIC_COLUMNS {
        let c = df.column(m).unwrap();
        assert!(
            c.get(2).unwrap().is_null(),
            "{m} of the failed run is not null"
        );
    }
    assert_eq!(
        df.column("status").unwrap().str().unwrap().get(2),
        Some("integrator diverged")
    );
    assert_eq!(
        df.column("status").unwrap().str().unwrap().get(0),
        Some("ok")
    );
    // Factors of the failed run are kept.
    assert_eq!(f64_at(&df, "tank.fill", 2), Some(0.25));

    // Run 1 lifted, run 0 did not.
    assert_eq!(f64_at(&df, "lltr_max", 1), Some(0.8));
    assert_eq!(
        df.column("wheel_lift").unwrap().bool().unwrap().get(1),
        Some(true)
    );
    assert_eq!(
        df.column("wheel_lift").unwrap().bool().unwrap().get(0),
        Some(false)
    );
    assert_eq!(f64_at(&df, "t_lift", 1), Some(3.25));
    assert_eq!(f64_at(&df, "t_lift", 0), None);
    assert_eq!(
        df.column("lift_axle").unwrap().str().unwrap().get(1),
        Some("front")
    );
    assert_eq!(df.column("lift_axle").unwrap().str().unwrap().get(0), None);
    assert_eq!(
        df.column("peak_axle").unwrap().str().unwrap().get(0),
        Some("rear")
    );
    assert_eq!(u64_at(&df, "seed", 7), Some(1007));
    assert_eq!(df.column("run").unwrap().dtype(), &DataType::UInt64);
    assert_eq!(df.column("status").unwrap().null_count(), 0);
}

#[test]
fn completed_chunks_ignores_tmp_files_and_stale_ones_are_removed_per_shard() {
    let tmp = tempfile::tempdir().unwrap();
    assert!(completed_chunks(tmp.path()).unwrap().is_empty());
    let data = dataset();
    write_chunks(
        tmp.path(),
        &[(0, &data[..2]), (7, &data[2..4]), (1_234_567, &data[4..])],
    );
    let runs = runs_dir(tmp.path());
    assert!(runs.join("part-000007.parquet").is_file());
    fs::write(runs.join(".part-000003.parquet.4242.tmp"), b"partial").unwrap();
    fs::write(runs.join(".part-000004.parquet.4243.tmp"), b"partial").unwrap();
    fs::write(runs.join("part-abc.parquet"), b"junk").unwrap();
    fs::write(runs.join("notes.txt"), b"junk").unwrap();
    let done = completed_chunks(tmp.path()).unwrap();
    assert_eq!(done.into_iter().collect::<Vec<_>>(), vec![0, 7, 1_234_567]);
    // A shard owning odd chunks cleans chunk 3's leftover, not chunk 4's.
    remove_stale_parts(tmp.path(), |c| c % 2 == 1).unwrap();
    assert!(!runs.join(".part-000003.parquet.4242.tmp").exists());
    assert!(runs.join(".part-000004.parquet.4243.tmp").exists());
    fs::remove_file(runs.join(".part-000004.parquet.4243.tmp")).unwrap();
    // No temporary file is left behind by write_part itself.
    assert!(
        fs::read_dir(&runs).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .ends_with(".tmp"))
    );
    // Readers only see the real parts.
    assert_eq!(read_runs(tmp.path()).unwrap().height(), data.len());
}

#[test]
fn chunk_builder_clear_keeps_capacity() {
    let mut b = ChunkBuilder::new(&factors(), 8);
    for r in dataset() {
        b.push(&r);
    }
    assert_eq!(b.len(), 8);
    b.clear();
    assert!(b.is_empty());
    assert!(b.run.capacity() >= 8 && b.factors[0].capacity() >= 8);
    assert_eq!(b.to_dataframe().unwrap().height(), 0);
}

#[test]
fn history_round_trips_through_csv_and_parquet() {
    let tmp = tempfile::tempdir().unwrap();
    let t = [0.0, 0.1, 0.2, 1.0 / 3.0];
    let f = [1.0e-17, -2.5, f64::MAX, 123456.789];
    let cols: [(&str, &[f64]); 2] = [("t", &t), ("force, FL", &f)];

    let csv = tmp.path().join("h.csv");
    write_history(&csv, &cols).unwrap();
    let text = fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,\"force, FL\""));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 4);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row[0].to_bits(), t[i].to_bits());
        assert_eq!(row[1].to_bits(), f[i].to_bits());
    }

    let pq = tmp.path().join("h.parquet");
    write_history(&pq, &cols).unwrap();
    let df = ParquetReader::new(File::open(&pq).unwrap())
        .finish()
        .unwrap();
    assert_eq!(df.height(), 4);
    let back: Vec<f64> = df
        .column("force, FL")
        .unwrap()
        .f64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    assert_eq!(back, f);

    assert!(write_history(&tmp.path().join("h.txt"), &cols).is_err());
    let short: [(&str, &[f64]); 2] = [("t", &t), ("x", &f[..2])];
    assert!(write_history(&tmp.path().join("h2.csv"), &short).is_err());
}
