//! Where and how a results file was made: program, commit, compiler, machine, time.

use serde::{Deserialize, Serialize};

/// The metadata of a results file. Not deterministic: `compare` and `merge` never compare it
/// as a metric, but `compare` prints it so that a reader knows which machine each file came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Meta {
    /// `"edhdp"`.
    pub generator: String,
    /// The crate version.
    pub version: String,
    /// The git commit the program was built from, or `"unknown"`.
    pub git_commit: String,
    /// Whether the work tree had uncommitted changes at build time: `"yes"`, `"no"` or `"unknown"`.
    pub git_dirty: String,
    /// `rustc --version` of the compiler that built the program.
    pub rustc: String,
    /// The CPU model, from `/proc/cpuinfo` where there is one.
    pub cpu: String,
    /// Logical cores available.
    pub cores: usize,
    /// Worker threads used.
    pub threads: usize,
    /// When the file was written, UTC, RFC 3339.
    pub created_utc: String,
    /// The command line.
    pub command: Vec<String>,
}

impl Meta {
    /// The metadata of this process, run with `threads` worker threads.
    pub fn now(threads: usize) -> Self {
        Self {
            generator: env!("CARGO_PKG_NAME").into(),
            version: env!("CARGO_PKG_VERSION").into(),
            git_commit: env!("EDHDP_GIT_COMMIT").into(),
            git_dirty: env!("EDHDP_GIT_DIRTY").into(),
            rustc: env!("EDHDP_RUSTC").into(),
            cpu: cpu_model(),
            cores: std::thread::available_parallelism().map_or(1, usize::from),
            threads,
            created_utc: utc_now(),
            // An argument that is not UTF-8 (a file name) is kept, its bad bytes as U+FFFD:
            // `std::env::args` would panic on it.
            command: std::env::args_os()
                .map(|a| a.to_string_lossy().into_owned())
                .collect(),
        }
    }

    /// One line for a reader: CPU, cores, commit.
    pub fn machine(&self) -> String {
        let commit: String = self.git_commit.chars().take(10).collect();
        let dirty = if self.git_dirty == "yes" {
            ", dirty"
        } else {
            ""
        };
        format!(
            "{} ({} cores, {} threads), commit {commit}{dirty}, {}",
            self.cpu, self.cores, self.threads, self.created_utc
        )
    }
}

fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string())
}

/// The current time, UTC, as `YYYY-MM-DDTHH:MM:SSZ`.
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    utc_from_unix(secs)
}

/// `secs` after the Unix epoch as `YYYY-MM-DDTHH:MM:SSZ` (proleptic Gregorian calendar).
pub fn utc_from_unix(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    // Howard Hinnant's civil_from_days.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn utc_dates() {
        assert_eq!(super::utc_from_unix(0), "1970-01-01T00:00:00Z");
        assert_eq!(super::utc_from_unix(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(super::utc_from_unix(1_796_979_723), "2026-12-11T09:02:03Z");
        assert_eq!(super::utc_from_unix(1_709_251_199), "2024-02-29T23:59:59Z");
    }
}
