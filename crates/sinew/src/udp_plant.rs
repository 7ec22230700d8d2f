//! A simulated hand behind the UDP protocol ([`crate::udp`]): the plant of a hand file
//! (`sinew-sim`, with its sensors) that applies the newest command of each finger, steps its
//! physics for one control period and sends each finger's measurement, dropping a fraction of
//! its datagrams and delaying some, as a network would. For testing a hardware loop without
//! the hardware (`examples/hardware_loop.rs`, `docs/hardware.md`).

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};

use sinew_control::Measurement;
use sinew_core::MAX_TENDONS;
use sinew_sim::{
    FingerStart, HandModel, HandSim, HandSimError, PlantOptions, Rng, SensorParams, SensorReadings,
    Sensors, TendonVector,
};
use sinew_urdf::Hand;

use crate::hardware::Sample;
use crate::udp::{MAX_DATAGRAM, decode_command, encode_measurement};

/// How the simulated network misbehaves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NetworkFaults {
    /// Fraction of measurement datagrams dropped, in [0, 1].
    pub loss: f64,
    /// Largest extra delay of a measurement, s (each gets a uniform delay in [0, this]).
    pub max_delay: f64,
    /// Seed of the drops and delays.
    pub seed: u64,
}

impl Default for NetworkFaults {
    fn default() -> Self {
        Self {
            loss: 0.0,
            max_delay: 0.0,
            seed: 1,
        }
    }
}

/// Most measurements held back for delayed sending.
const DELAY_QUEUE: usize = 4096;

/// The simulated hand (see the module docs).
#[derive(Debug)]
pub struct UdpPlant {
    sim: HandSim,
    sensors: Vec<Sensors>,
    readings: Vec<SensorReadings>,
    commands: Vec<TendonVector>,
    last_command: Vec<u64>,
    seq: Vec<u64>,
    substeps: usize,
    period: f64,
    socket: UdpSocket,
    peer: SocketAddr,
    faults: NetworkFaults,
    rng: Rng,
    queue: Vec<(f64, usize, [u8; MAX_DATAGRAM])>,
    buf: [u8; MAX_DATAGRAM + 1],
    garbage: u64,
    dropped: u64,
}

/// Why the plant could not be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlantError {
    /// The plant model.
    #[error(transparent)]
    Sim(#[from] HandSimError),
    /// The sensors.
    #[error("sensors: {0}")]
    Sensors(#[from] sinew_sim::SimError),
    /// The socket.
    #[error("socket: {0}")]
    Io(#[from] std::io::Error),
    /// A bad argument (named).
    #[error("{0}")]
    Argument(String),
}

impl UdpPlant {
    /// The plant of `hand` (default plant options and sensors), at rest at q = 0, stepped in
    /// periods of `period` s, on a socket bound to `local` sending to `peer`.
    ///
    /// # Errors
    /// A plant that cannot be built, a period that is not a whole number of physics steps,
    /// faults out of range, or a socket error.
    pub fn new(
        hand: &Hand,
        period: f64,
        local: SocketAddr,
        peer: SocketAddr,
        faults: NetworkFaults,
    ) -> Result<Self, PlantError> {
        if !(0.0..=1.0).contains(&faults.loss) {
            return Err(PlantError::Argument(format!(
                "loss = {} must be in [0, 1]",
                faults.loss
            )));
        }
        if !(0.0..=1.0).contains(&faults.max_delay) {
            return Err(PlantError::Argument(format!(
                "max_delay = {} s must be in [0, 1] s",
                faults.max_delay
            )));
        }
        let model = HandModel::from_hand(hand, &PlantOptions::default())
            .map_err(|e| PlantError::Argument(e.to_string()))?;
        let starts: Vec<FingerStart> = hand
            .fingers()
            .iter()
            .map(|f| FingerStart::at_rest(f.joints().len(), f.bounds()))
            .collect();
        let sim = HandSim::from_model(model, &starts)?;
        let steps = period / sim.dt();
        let substeps = steps.round() as usize;
        if substeps == 0 || (steps - substeps as f64).abs() > 1e-6 * steps {
            return Err(PlantError::Argument(format!(
                "period {period} s is not a whole number of physics steps of {} s",
                sim.dt()
            )));
        }
        let sensors = hand
            .fingers()
            .iter()
            .enumerate()
            .map(|(i, f)| {
                Sensors::new(
                    SensorParams::default().for_finger(f.tension_gauge()),
                    faults.seed.wrapping_add(i as u64),
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        let commands = sim.fingers().iter().map(|f| f.state().x).collect();
        let fingers = hand.fingers().len();
        let socket = UdpSocket::bind(local)?;
        socket.set_nonblocking(true)?;
        Ok(Self {
            sim,
            sensors,
            readings: vec![SensorReadings::default(); fingers],
            commands,
            last_command: vec![0; fingers],
            seq: vec![0; fingers],
            substeps,
            period,
            socket,
            peer,
            faults,
            rng: Rng::new(faults.seed ^ 0x5EED),
            queue: Vec::with_capacity(DELAY_QUEUE),
            buf: [0; MAX_DATAGRAM + 1],
            garbage: 0,
            dropped: 0,
        })
    }

    /// The bound address.
    ///
    /// # Errors
    /// As [`UdpSocket::local_addr`].
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// Sends to `peer` from now on.
    pub fn set_peer(&mut self, peer: SocketAddr) {
        self.peer = peer;
    }

    /// Replaces the network faults (their seed is kept).
    ///
    /// # Errors
    /// Faults out of range; nothing changes.
    pub fn set_faults(&mut self, loss: f64, max_delay: f64) -> Result<(), PlantError> {
        if !(0.0..=1.0).contains(&loss) || !(0.0..=1.0).contains(&max_delay) {
            return Err(PlantError::Argument(format!(
                "loss = {loss} and max_delay = {max_delay} s must be in [0, 1]"
            )));
        }
        self.faults.loss = loss;
        self.faults.max_delay = max_delay;
        Ok(())
    }

    /// The simulation (true state and tensions).
    pub fn sim(&self) -> &HandSim {
        &self.sim
    }

    /// Command datagrams that were malformed and ignored.
    pub fn garbage(&self) -> u64 {
        self.garbage
    }

    /// Measurement datagrams dropped on purpose ([`NetworkFaults::loss`]).
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// The sequence number of the last command applied to finger `i` (0: none).
    pub fn last_command(&self, i: usize) -> u64 {
        self.last_command[i]
    }

    fn uniform(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// One control period: take the newest command of each finger (older or repeated ones
    /// are ignored), step the physics, send the measurements (some dropped, some delayed),
    /// and release delayed ones that are due.
    ///
    /// # Errors
    /// A physics step that fails, or a socket error.
    pub fn tick(&mut self) -> Result<(), PlantError> {
        loop {
            match self.socket.recv(&mut self.buf) {
                Ok(len) => match decode_command(&self.buf[..len]) {
                    Some((i, seq, n, x_d))
                        if i < self.commands.len()
                            && self.sim.fingers()[i].model().joints() == n =>
                    {
                        if seq > self.last_command[i] {
                            self.commands[i][..n + 1].copy_from_slice(&x_d[..n + 1]);
                            self.last_command[i] = seq;
                        }
                    }
                    _ => self.garbage += 1,
                },
                Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                Err(e) if e.kind() == ErrorKind::ConnectionRefused => break,
                Err(e) => return Err(e.into()),
            }
        }
        for _ in 0..self.substeps {
            self.sim.step(&self.commands)?;
        }
        let now = self.sim.time();
        for i in 0..self.commands.len() {
            let f = &self.sim.fingers()[i];
            self.sensors[i].read(f, &mut self.readings[i]);
            let r = &self.readings[i];
            let n = f.model().joints();
            let m = n + 1;
            let mut meas = Measurement::zeroed(n);
            meas.q[..n].copy_from_slice(&r.joint_position[..n]);
            meas.x[..m].copy_from_slice(&r.actuator_position[..m]);
            meas.x_dot[..m].copy_from_slice(&r.actuator_velocity[..m]);
            meas.f[..m].copy_from_slice(&r.tension[..m]);
            self.seq[i] += 1;
            let sample = Sample {
                seq: self.seq[i],
                applied: self.last_command[i],
                measurement: meas,
            };
            if self.uniform() < self.faults.loss {
                self.dropped += 1;
                continue;
            }
            let mut datagram = [0u8; MAX_DATAGRAM];
            let len = encode_measurement(&mut datagram, i as u16, &sample);
            let delay = self.faults.max_delay * self.uniform();
            if delay > 0.0 && self.queue.len() < DELAY_QUEUE {
                self.queue.push((now + delay, len, datagram));
            } else {
                self.send(&datagram[..len])?;
            }
        }
        // Release what is due (in the order it falls due).
        let mut k = 0;
        while k < self.queue.len() {
            if self.queue[k].0 <= now + 0.5 * self.period {
                let (_, len, datagram) = self.queue.swap_remove(k);
                self.send(&datagram[..len])?;
            } else {
                k += 1;
            }
        }
        Ok(())
    }

    fn send(&self, datagram: &[u8]) -> Result<(), PlantError> {
        match self.socket.send_to(datagram, self.peer) {
            Ok(_) => Ok(()),
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::WouldBlock | ErrorKind::ConnectionRefused
                ) =>
            {
                Ok(())
            }
            Err(e) => Err(e.into()),
        }
    }

    /// The true tensions of finger `i` (finger side of each conduit), N.
    pub fn true_tensions(&self, i: usize) -> [f64; MAX_TENDONS] {
        self.sim.fingers()[i].outputs().tension_finger
    }
}
