//! Running the hand controller on hardware: a [`HandIo`] trait for the measurements in and
//! the commands out, and a [`LoopRunner`] that ticks the controllers at a fixed period,
//! holds a finger whose measurement is lost, late or repeated, and keeps the statistics a
//! real-time loop needs (`docs/hardware.md`).
//!
//! Fault rules, per finger and tick:
//! * a **fresh** measurement (sequence number above the last one used) has the controller's
//!   gauge offsets (a hand file's `gauge_offset`s) taken out of its tensions
//!   ([`HandController::correct_tensions`]) and is ticked through the finger's controller;
//! * **none** arrived, or only one with a sequence number at or below the last one used (a
//!   duplicate or a reordered packet), gives [`Fault::NoMeasurement`] and the finger's holding
//!   command ([`FingerController::hold`](sinew_control::FingerController::hold)): a
//!   measurement is never applied twice;
//! * the next fresh one resumes control.
//!
//! Every tick is counted as on time or as a missed deadline (its work, from the deadline it
//! was due at, took longer than the period); latencies are measured from a command's
//! sending to the first measurement that says the plant applied it.

use std::time::{Duration, Instant};

use sinew_control::{Command, ControlError, Fault, HandController, Measurement, Setpoint};

/// One finger's measurement as it arrives from the hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// The hand's sequence number of this measurement (increasing per finger).
    pub seq: u64,
    /// The sequence number of the last command the hand had applied when it measured
    /// (0: none yet); the loop measures its latency from it.
    pub applied: u64,
    /// q, x, ẋ and f, SI.
    pub measurement: Measurement,
}

/// The hand's side of a control loop: measurements in, commands out. Implementations must
/// not allocate in [`read`](Self::read) and [`write`](Self::write) after construction.
pub trait HandIo {
    /// What can go wrong with the transport.
    type Error: std::error::Error;

    /// The newest measurement of each finger that arrived since the last call, into
    /// `samples[finger]` (`None` where nothing arrived). Never blocks.
    ///
    /// # Errors
    /// A transport failure (not a lost or malformed packet: those are dropped and counted).
    fn read(&mut self, samples: &mut [Option<Sample>]) -> Result<(), Self::Error>;

    /// Sends each finger's command, tagged with the loop's sequence number `seq`.
    ///
    /// # Errors
    /// A transport failure.
    fn write(&mut self, seq: u64, commands: &[Command]) -> Result<(), Self::Error>;
}

/// Longest latency the histogram resolves, µs; longer ones count in its last bin.
pub const LATENCY_HISTOGRAM_US: usize = 100_000;
/// How many sent commands the loop remembers, to match the hand's `applied` numbers.
const SENT_RING: usize = 4096;

/// What a [`LoopRunner`] has counted.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopStats {
    /// Ticks run.
    pub ticks: u64,
    /// Ticks whose work ended before their deadline.
    pub ticks_on_time: u64,
    /// Ticks whose work ended after their deadline.
    pub missed_deadlines: u64,
    /// Finger-ticks without a fresh measurement.
    pub lost_packets: u64,
    /// Measurements refused because their sequence number was not new (duplicated or
    /// reordered).
    pub stale_packets: u64,
    latency_us: Vec<u32>,
    latency_count: u64,
    latency_max_us: f64,
}

impl LoopStats {
    fn new() -> Self {
        Self {
            ticks: 0,
            ticks_on_time: 0,
            missed_deadlines: 0,
            lost_packets: 0,
            stale_packets: 0,
            latency_us: vec![0; LATENCY_HISTOGRAM_US + 1],
            latency_count: 0,
            latency_max_us: 0.0,
        }
    }

    fn record_latency(&mut self, seconds: f64) {
        let us = seconds * 1e6;
        let bin = if us.is_finite() && us > 0.0 {
            (us as usize).min(LATENCY_HISTOGRAM_US)
        } else {
            0
        };
        self.latency_us[bin] += 1;
        self.latency_count += 1;
        self.latency_max_us = self.latency_max_us.max(us);
    }

    /// The `p`-quantile of the measured latencies (p in [0, 1]), µs, to 1 µs; `None` before
    /// any was measured.
    pub fn latency_quantile_us(&self, p: f64) -> Option<f64> {
        if self.latency_count == 0 {
            return None;
        }
        let rank = (p.clamp(0.0, 1.0) * (self.latency_count - 1) as f64).round() as u64;
        let mut seen = 0;
        for (us, &count) in self.latency_us.iter().enumerate() {
            seen += u64::from(count);
            if seen > rank {
                return Some(us as f64);
            }
        }
        Some(LATENCY_HISTOGRAM_US as f64)
    }

    /// The largest measured latency, µs (0 before any).
    pub fn latency_max_us(&self) -> f64 {
        self.latency_max_us
    }

    /// Latencies measured.
    pub fn latency_count(&self) -> u64 {
        self.latency_count
    }
}

/// Ticks a [`HandController`] against a [`HandIo`] at a fixed period (see the module docs).
#[derive(Debug)]
pub struct LoopRunner {
    controller: HandController,
    period: Duration,
    samples: Vec<Option<Sample>>,
    last_seq: Vec<u64>,
    missing: Vec<u64>,
    commands: Vec<Command>,
    sent: Vec<(u64, Instant)>,
    seq: u64,
    stats: LoopStats,
    deadline: Option<Instant>,
}

impl LoopRunner {
    /// A loop for `controller` with period `period_s` (s, the controllers' period).
    ///
    /// # Errors
    /// [`ControlError::InvalidPeriod`] unless `period_s` is finite and in (0, 1] s.
    pub fn new(controller: HandController, period_s: f64) -> Result<Self, ControlError> {
        if !(period_s > 0.0 && period_s <= 1.0) {
            return Err(ControlError::InvalidPeriod { value: period_s });
        }
        let fingers = controller.len();
        let commands = (0..fingers)
            .map(|i| {
                controller
                    .finger(i)
                    .map_or(Command::zeroed(1), |c| *c.last_command())
            })
            .collect();
        Ok(Self {
            controller,
            period: Duration::from_secs_f64(period_s),
            samples: vec![None; fingers],
            last_seq: vec![0; fingers],
            missing: vec![0; fingers],
            commands,
            sent: vec![(0, Instant::now()); SENT_RING],
            seq: 0,
            stats: LoopStats::new(),
            deadline: None,
        })
    }

    /// The controllers (gains and setpoints may be changed between ticks).
    pub fn controller_mut(&mut self) -> &mut HandController {
        &mut self.controller
    }

    /// The controllers.
    pub fn controller(&self) -> &HandController {
        &self.controller
    }

    /// The commands of the last tick, one per finger.
    pub fn commands(&self) -> &[Command] {
        &self.commands
    }

    /// The counts so far.
    pub fn stats(&self) -> &LoopStats {
        &self.stats
    }

    /// One tick, now: read, control or hold each finger, write. `setpoints[i]` is finger i's.
    /// No allocation.
    ///
    /// # Errors
    /// The transport's error; the tick is still counted.
    pub fn tick<Io: HandIo>(
        &mut self,
        io: &mut Io,
        setpoints: &[Setpoint],
    ) -> Result<(), Io::Error> {
        let started = Instant::now();
        let due = self.deadline.unwrap_or(started) + self.period;
        let read = io.read(&mut self.samples);
        let now = Instant::now();
        for i in 0..self.commands.len() {
            let fresh = match self.samples[i].take() {
                Some(mut s) if s.seq > self.last_seq[i] => {
                    // The hand's readings less the file's gauge offsets.
                    self.controller.correct_tensions(i, &mut s.measurement);
                    Some(s)
                }
                Some(_) => {
                    self.stats.stale_packets += 1;
                    None
                }
                None => None,
            };
            let Some(ctrl) = self.controller.finger_mut(i) else {
                continue;
            };
            match fresh {
                Some(s) => {
                    self.last_seq[i] = s.seq;
                    self.missing[i] = 0;
                    if s.applied > 0 {
                        let (seq, at) = self.sent[(s.applied as usize) % SENT_RING];
                        if seq == s.applied {
                            self.stats
                                .record_latency(now.duration_since(at).as_secs_f64());
                        }
                    }
                    let sp = setpoints
                        .get(i)
                        .copied()
                        .unwrap_or(Setpoint::zeroed(s.measurement.joints));
                    self.commands[i] = *ctrl.tick(&s.measurement, &sp);
                }
                None => {
                    self.missing[i] += 1;
                    self.stats.lost_packets += 1;
                    self.commands[i] = *ctrl.hold(Fault::NoMeasurement {
                        ticks: self.missing[i],
                    });
                }
            }
        }
        self.seq += 1;
        self.sent[(self.seq as usize) % SENT_RING] = (self.seq, Instant::now());
        let written = io.write(self.seq, &self.commands);
        self.stats.ticks += 1;
        if Instant::now() <= due {
            self.stats.ticks_on_time += 1;
        } else {
            self.stats.missed_deadlines += 1;
        }
        self.deadline = Some(due);
        read.and(written)
    }

    /// Runs ticks at the period until `ticks` have run, sleeping (then spinning for the last
    /// 200 µs) to each deadline; `setpoints(tick, &mut setpoints)` may change the setpoints
    /// before each tick. A deadline that has passed is not waited for (the loop does not
    /// try to catch up by running ticks early).
    ///
    /// # Errors
    /// The first transport error.
    pub fn run<Io: HandIo>(
        &mut self,
        io: &mut Io,
        ticks: u64,
        setpoints: &mut [Setpoint],
        mut update: impl FnMut(u64, &mut [Setpoint]),
    ) -> Result<(), Io::Error> {
        let mut next = Instant::now();
        self.deadline = Some(next);
        for k in 0..ticks {
            update(k, setpoints);
            self.deadline = Some(next);
            self.tick(io, setpoints)?;
            next += self.period;
            let now = Instant::now();
            if next > now {
                let wait = next - now;
                if wait > Duration::from_micros(200) {
                    std::thread::sleep(wait - Duration::from_micros(200));
                }
                while Instant::now() < next {
                    std::hint::spin_loop();
                }
            } else {
                next = now;
            }
        }
        Ok(())
    }
}
