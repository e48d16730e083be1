//! The clocks a run is timed by: its wall time and its CPU time, read once before and once
//! after the whole run (never inside the per-step loop). Machine-dependent: never a
//! deterministic metric.

use crate::experiment::record::RunTiming;
use std::time::Instant;

/// Which CPU clock a [`Stopwatch`] reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CpuClock {
    /// The calling thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`): a run of a Rust learner,
    /// which runs on one thread from start to end.
    Thread,
    /// The whole process's CPU time (`CLOCK_PROCESS_CPUTIME_ID`): a run of a learner from
    /// outside the registry (Python, whose torch may compute on threads of its own).
    Process,
}

impl CpuClock {
    /// The clock's reading in seconds, or `None` when the system cannot read it.
    pub fn seconds(self) -> Option<f64> {
        let id = match self {
            CpuClock::Thread => libc::CLOCK_THREAD_CPUTIME_ID,
            CpuClock::Process => libc::CLOCK_PROCESS_CPUTIME_ID,
        };
        let mut t = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `t` is a valid, writable timespec for the call's duration.
        let rc = unsafe { libc::clock_gettime(id, &mut t) };
        (rc == 0).then_some(t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9)
    }
}

/// The wall and CPU clocks read at a run's start; [`Stopwatch::stop`] reads them again.
#[derive(Clone, Copy, Debug)]
pub struct Stopwatch {
    wall: Instant,
    clock: CpuClock,
    cpu: Option<f64>,
}

impl Stopwatch {
    /// Starts both clocks (the CPU clock `clock`).
    pub fn start(clock: CpuClock) -> Self {
        Self {
            wall: Instant::now(),
            clock,
            cpu: clock.seconds(),
        }
    }

    /// The wall and CPU seconds since [`Stopwatch::start`]; the CPU seconds are absent when
    /// the clock could not be read either time (or gave no finite, non-negative difference).
    pub fn stop(&self) -> RunTiming {
        let wall_seconds = self.wall.elapsed().as_secs_f64();
        let cpu_seconds = self
            .cpu
            .zip(self.clock.seconds())
            .map(|(start, end)| end - start)
            .filter(|s| s.is_finite() && *s >= 0.0);
        RunTiming {
            wall_seconds,
            cpu_seconds,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_clocks_read_and_count_work_done() {
        for clock in [CpuClock::Thread, CpuClock::Process] {
            let watch = Stopwatch::start(clock);
            // Busy work the optimiser cannot drop.
            let mut x = 1.0f64;
            for i in 0..2_000_000 {
                x = std::hint::black_box(x * 1.000_000_1 + i as f64 * 1e-12);
            }
            let t = watch.stop();
            let cpu = t.cpu_seconds.expect("Linux reads both CPU clocks");
            assert!(cpu > 0.0 && cpu.is_finite(), "{clock:?}: {cpu}");
            assert!(t.wall_seconds > 0.0 && t.wall_seconds.is_finite());
            assert!(x.is_finite());
        }
    }

    #[test]
    fn a_sleeping_thread_spends_wall_time_not_cpu_time() {
        let watch = Stopwatch::start(CpuClock::Thread);
        std::thread::sleep(std::time::Duration::from_millis(50));
        let t = watch.stop();
        assert!(t.wall_seconds >= 0.05, "{t:?}");
        assert!(t.cpu_seconds.unwrap() < 0.04, "{t:?}");
    }
}
