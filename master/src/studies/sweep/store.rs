//! A sweep's results on disk: one JSON file per task in `<out>/points/`, named by the task's
//! key and written atomically, so a sweep stopped at any moment keeps every finished task and a
//! rerun (here, or on a cluster) runs only the rest.

use super::task::{Record, Task};
use cosim::output::write_atomically;
use std::path::{Path, PathBuf};

/// The points folder of a sweep's output folder.
#[derive(Debug, Clone)]
pub struct Store {
    dir: PathBuf,
}

impl Store {
    /// Opens (creating) `<out>/points`.
    pub fn open(out: &Path) -> Result<Store, String> {
        let dir = out.join("points");
        std::fs::create_dir_all(&dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
        Ok(Store { dir })
    }

    fn file(&self, key: &str) -> PathBuf {
        self.dir.join(format!("{key}.json"))
    }

    /// The stored record of `task`, if one was written for exactly its inputs (a file that does
    /// not parse, or holds other inputs, counts as not done and is rewritten; a task without a
    /// key, which planning refuses, has none).
    pub fn done(&self, task: &Task) -> Option<Record> {
        let text = std::fs::read_to_string(self.file(&task.key().ok()?)).ok()?;
        let record: Record = serde_json::from_str(&text).ok()?;
        let same = record.task.values == task.values
            && record.task.run == task.run
            && record.task.settings == task.settings;
        same.then(|| Record {
            task: task.clone(),
            ..record
        })
    }

    /// Writes `record` atomically under its key; a record that would not read back (a figure
    /// JSON cannot hold) is refused, never stored to be run again and again.
    pub fn save(&self, record: &Record) -> Result<(), String> {
        let file = self.file(&record.key);
        let json = serde_json::to_string_pretty(record).map_err(|e| e.to_string())?;
        if let Err(e) = serde_json::from_str::<Record>(&json) {
            return Err(format!(
                "the result of {} would not read back from {} ({e}): not stored",
                record.task.label(),
                file.display()
            ));
        }
        write_atomically(&file, json.as_bytes()).map_err(|e| format!("{}: {e}", file.display()))
    }
}
