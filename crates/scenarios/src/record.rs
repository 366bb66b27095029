//! A run's output directory kept consistent when a run is interrupted: every file goes in whole
//! ([`crate::write_atomic`]: a temporary file renamed into place), and `summary.json` records the
//! run's parameters and the files it has written, with `"complete": false` from the moment the run
//! starts until its last file is in place. A reader of an interrupted run's directory therefore
//! sees an incomplete summary, and knows that any file it does not list is from an earlier run.

use std::path::{Path, PathBuf};

use anyhow::Result;
use serde_json::{json, Map, Value};

/// The record of one run in its output directory.
pub struct RunRecord {
    dir: PathBuf,
    parameters: Value,
    files: Vec<String>,
}

impl RunRecord {
    /// Checks that `dir` takes files ([`crate::writable_dir`]) and marks it as holding a run in
    /// progress: `summary.json` = `{"complete": false, "parameters": …, "files": []}`, replacing
    /// the summary of any earlier run there.
    pub fn begin(dir: &Path, parameters: Value) -> Result<Self> {
        crate::writable_dir(dir)?;
        let r = Self {
            dir: dir.to_path_buf(),
            parameters,
            files: vec![],
        };
        r.write_summary(false, Map::new())?;
        Ok(r)
    }

    /// The output directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Writes the file `name` of this run whole, and lists it in the summary.
    pub fn write(&mut self, name: &str, bytes: impl AsRef<[u8]>) -> Result<()> {
        crate::write_atomic(&self.dir.join(name), bytes.as_ref())?;
        if !self.files.iter().any(|f| f == name) {
            self.files.push(name.to_string());
        }
        Ok(())
    }

    /// Rewrites the incomplete summary with the results so far (after each part of a run with
    /// several, so that an interruption keeps what was finished).
    pub fn progress(&self, results: Map<String, Value>) -> Result<()> {
        self.write_summary(false, results)
    }

    /// The run's last act: `summary.json` with its results, parameters, files and
    /// `"complete": true`.
    pub fn finish(self, results: Map<String, Value>) -> Result<()> {
        self.write_summary(true, results)
    }

    fn write_summary(&self, complete: bool, results: Map<String, Value>) -> Result<()> {
        let mut s = Map::new();
        s.insert("complete".into(), json!(complete));
        s.insert("parameters".into(), self.parameters.clone());
        s.insert("files".into(), json!(self.files));
        for (k, v) in results {
            s.insert(k, v);
        }
        crate::write_atomic(
            &self.dir.join("summary.json"),
            serde_json::to_string_pretty(&Value::Object(s))?.as_bytes(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(dir: &Path) -> Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
    }

    /// A run in progress is marked incomplete from its start (over an earlier run's complete
    /// summary), lists only its own files, and is complete only after `finish`; a rewritten file
    /// replaces the old one whole and leaves no temporary behind.
    #[test]
    fn an_unfinished_run_is_marked_and_lists_its_own_files() {
        let dir = std::env::temp_dir().join(format!("scenarios-record-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("summary.json"), r#"{"complete": true}"#).unwrap();
        std::fs::write(dir.join("old.csv"), "from an earlier run").unwrap();
        let mut r = RunRecord::begin(&dir, json!({"steps": 10})).unwrap();
        let s = summary(&dir);
        assert_eq!(s["complete"], json!(false));
        assert_eq!(s["parameters"]["steps"], json!(10));
        assert_eq!(s["files"], json!([]));
        r.write("a.csv", "1\n").unwrap();
        r.write("a.csv", "2\n").unwrap();
        let mut res = Map::new();
        res.insert("a".into(), json!(1.5));
        r.progress(res.clone()).unwrap();
        let s = summary(&dir);
        assert_eq!(
            (s["complete"].clone(), s["files"].clone()),
            (json!(false), json!(["a.csv"]))
        );
        assert_eq!(s["a"], json!(1.5));
        r.finish(res).unwrap();
        assert_eq!(summary(&dir)["complete"], json!(true));
        assert_eq!(std::fs::read_to_string(dir.join("a.csv")).unwrap(), "2\n");
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(!names.iter().any(|n| n.contains(".tmp-")), "{names:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
