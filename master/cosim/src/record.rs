//! Streaming a run's probes to CSV as it goes, each column named with its unit; what was
//! written survives a failed run.

use crate::simulate::Probe;
use crate::simulate::{RunError, Simulation};
use model_description::ValueKind;
use std::path::{Path, PathBuf};

/// Streams probe values to a CSV file as the run goes; what was written survives a failure.
pub struct Recorder {
    path: PathBuf,
    writer: csv::Writer<std::io::BufWriter<std::fs::File>>,
    probes: Vec<Probe>,
    /// The text of each column (time first), reused from row to row.
    row: Vec<String>,
    /// The time of the last row written \[s\].
    last_time: Option<f64>,
}

impl Recorder {
    /// Creates `path` with a header `time` + `names`.
    pub fn create(
        path: &Path,
        sim: &mut Simulation,
        names: &[String],
    ) -> Result<Recorder, RunError> {
        let probes = names
            .iter()
            .map(|n| sim.probe(n))
            .collect::<Result<Vec<_>, _>>()?;
        let io = |source| RunError::Output {
            path: path.to_owned(),
            source,
        };
        // A missing folder is refused, as other tools refuse it: a typo in a path should not
        // quietly make a tree of folders.
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.is_dir() {
                return Err(io(std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    format!("the folder {} does not exist", dir.display()),
                )));
            }
        }
        let file = std::fs::File::create(path).map_err(io)?;
        let mut writer = csv::Writer::from_writer(std::io::BufWriter::new(file));
        // Each column names its unit, as `name [unit]` (pandas keeps it; numpy's names=True
        // makes it `name_unit`).
        let header: Vec<String> = std::iter::once("time [s]".to_owned())
            .chain(names.iter().map(|n| match sim.unit(n) {
                Some(u) if u != "1" => format!("{n} [{u}]"),
                _ => n.clone(),
            }))
            .collect();
        writer.write_record(&header).map_err(|e| io(e.into()))?;
        Ok(Recorder {
            path: path.to_owned(),
            writer,
            probes,
            row: vec![String::new(); names.len() + 1],
            last_time: None,
        })
    }

    /// Appends the current values as one row.
    pub fn record(&mut self, sim: &Simulation) -> Result<(), RunError> {
        use std::fmt::Write;
        // Each cell's text is rewritten in place: no allocation once the row has been seen.
        self.last_time = Some(sim.time);
        let (time, values) = self.row.split_first_mut().expect("a time column");
        time.clear();
        let _ = write!(time, "{:.6}", sim.time);
        for (cell, &p) in values.iter_mut().zip(&self.probes) {
            cell.clear();
            let _ = match p.kind() {
                // Shortest round-trip form, with an exponent for tiny and huge values (Display
                // would spell 1e-300 with 300 zeros).
                ValueKind::Real => write!(cell, "{:?}", sim.value(p)),
                // Integers, enumerations and booleans as the integers they are (7, not 7.0):
                // an i32 is exact in an f64.
                _ => write!(cell, "{}", sim.value(p) as i64),
            };
        }
        self.writer
            .write_record(&self.row)
            .map_err(|e| RunError::Output {
                path: self.path.clone(),
                source: e.into(),
            })
    }

    /// The time of the last row written \[s\], if any.
    pub fn last_time(&self) -> Option<f64> {
        self.last_time
    }

    /// Flushes buffered rows to the file.
    pub fn flush(&mut self) -> Result<(), RunError> {
        self.writer.flush().map_err(|source| RunError::Output {
            path: self.path.clone(),
            source,
        })?;
        self.writer
            .get_ref()
            .get_ref()
            .sync_data()
            .map_err(|source| RunError::Output {
                path: self.path.clone(),
                source,
            })
    }
}

impl Recorder {
    /// Ends a run that failed with `cause` at `time`: flushes the rows so far and says where
    /// they are. If even the flush fails, that is the error (the file is not to be trusted).
    pub fn stopped(&mut self, time: f64, cause: RunError) -> RunError {
        match self.flush() {
            Ok(()) => RunError::Stopped {
                results: self.path.clone(),
                source: Box::new(cause),
            },
            Err(e) => {
                log::error!("the run stopped at t = {time} s: {cause}");
                e
            }
        }
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        let _ = self.writer.flush();
    }
}
