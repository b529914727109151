//! CSV output of an experiment, written atomically.

use super::TrialRecord;
use crate::{Error, Result};
use std::io::Write;
use std::path::Path;

pub(super) fn atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> Result<()>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let io = |e: std::io::Error| Error::io(path.display(), e);
    std::fs::create_dir_all(dir).map_err(io)?;
    let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(io)?;
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        write(&mut w)?;
        w.flush().map_err(io)?;
    }
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

/// Writes every trial (without wall times, so that equal seeds give equal files) as CSV.
///
/// # Errors
/// [`ErrorKind::Io`](crate::ErrorKind::Io) naming the path.
pub fn write_trials_csv(path: &Path, records: &[TrialRecord]) -> Result<()> {
    atomically(path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        for r in records {
            csv.serialize(r)
                .map_err(|e| Error::io(path.display(), std::io::Error::other(e)))?;
        }
        csv.flush().map_err(|e| Error::io(path.display(), e))
    })
}

/// Writes one row per decision: its controller, level, trial and index, its wall time in
/// seconds, and the belief mass beyond the executed trajectory's table
/// ([`TrialRecord::uncovered`]), written so that it reads back exactly.
///
/// # Errors
/// [`ErrorKind::Io`](crate::ErrorKind::Io) naming the path.
pub fn write_decisions_csv(path: &Path, records: &[TrialRecord]) -> Result<()> {
    atomically(path, |w| {
        let io = |e| Error::io(path.display(), e);
        writeln!(w, "controller,level,trial,decision,seconds,uncovered").map_err(io)?;
        for r in records {
            for (i, (s, u)) in r.decide_seconds.iter().zip(&r.uncovered).enumerate() {
                let c = r.controller.name();
                writeln!(w, "{c},{},{},{i},{s:.9},{u:?}", r.level, r.trial).map_err(io)?;
            }
        }
        Ok(())
    })
}
