//! A small UDP protocol between a hand (or a simulated one) and its controller
//! (`docs/hardware.md`, "Protocol"): one datagram per finger and tick, little-endian,
//! fixed size for a finger of n joints.
//!
//! | datagram | bytes |
//! |---|---|
//! | header (both kinds) | magic `SNWM` (measurement) or `SNWC` (command), 4; version u16 = 1; finger u16; n u16; reserved u16 = 0; seq u64; applied u64 (commands: 0) |
//! | measurement body | q: n f64, x: n + 1 f64, ẋ: n + 1 f64, f: n + 1 f64 |
//! | command body | x_d: n + 1 f64 |
//!
//! A datagram of the wrong size, magic or version, for an unknown finger or joint count, or
//! with a non-finite number is counted ([`UdpHandIo::garbage`]) and ignored.

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};

use sinew_control::{Command, Measurement};
use sinew_core::{MAX_JOINTS, MAX_TENDONS};

use crate::hardware::{HandIo, Sample};

/// Protocol version.
pub const VERSION: u16 = 1;
/// Magic of a measurement datagram.
pub const MEASUREMENT_MAGIC: [u8; 4] = *b"SNWM";
/// Magic of a command datagram.
pub const COMMAND_MAGIC: [u8; 4] = *b"SNWC";
/// Header size, bytes.
pub const HEADER: usize = 4 + 2 + 2 + 2 + 2 + 8 + 8;
/// Largest datagram (a measurement of a finger of [`MAX_JOINTS`] joints), bytes.
pub const MAX_DATAGRAM: usize = HEADER + 8 * (MAX_JOINTS + 3 * MAX_TENDONS);

/// Size of a measurement datagram of a finger of `n` joints.
pub const fn measurement_size(n: usize) -> usize {
    HEADER + 8 * (n + 3 * (n + 1))
}

/// Size of a command datagram of a finger of `n` joints.
pub const fn command_size(n: usize) -> usize {
    HEADER + 8 * (n + 1)
}

fn header(buf: &mut [u8], magic: [u8; 4], finger: u16, n: u16, seq: u64, applied: u64) {
    buf[0..4].copy_from_slice(&magic);
    buf[4..6].copy_from_slice(&VERSION.to_le_bytes());
    buf[6..8].copy_from_slice(&finger.to_le_bytes());
    buf[8..10].copy_from_slice(&n.to_le_bytes());
    buf[10..12].copy_from_slice(&0u16.to_le_bytes());
    buf[12..20].copy_from_slice(&seq.to_le_bytes());
    buf[20..28].copy_from_slice(&applied.to_le_bytes());
}

fn put(buf: &mut [u8], at: &mut usize, values: &[f64]) {
    for v in values {
        buf[*at..*at + 8].copy_from_slice(&v.to_le_bytes());
        *at += 8;
    }
}

fn take(buf: &[u8], at: &mut usize, out: &mut [f64]) -> bool {
    let mut ok = true;
    for v in out {
        let mut b = [0u8; 8];
        b.copy_from_slice(&buf[*at..*at + 8]);
        *v = f64::from_le_bytes(b);
        ok &= v.is_finite();
        *at += 8;
    }
    ok
}

/// A parsed header: (magic, finger, n, seq, applied), if the version and size fit.
fn parse_header(buf: &[u8]) -> Option<([u8; 4], usize, usize, u64, u64)> {
    if buf.len() < HEADER {
        return None;
    }
    let u16_at = |i: usize| u16::from_le_bytes([buf[i], buf[i + 1]]);
    let u64_at = |i: usize| {
        let mut b = [0u8; 8];
        b.copy_from_slice(&buf[i..i + 8]);
        u64::from_le_bytes(b)
    };
    let magic = [buf[0], buf[1], buf[2], buf[3]];
    if u16_at(4) != VERSION {
        return None;
    }
    let n = u16_at(8) as usize;
    if n == 0 || n > MAX_JOINTS {
        return None;
    }
    Some((magic, u16_at(6) as usize, n, u64_at(12), u64_at(20)))
}

/// Encodes finger `finger`'s measurement into `buf`; returns the datagram's length.
pub fn encode_measurement(buf: &mut [u8; MAX_DATAGRAM], finger: u16, sample: &Sample) -> usize {
    let m = &sample.measurement;
    let n = m.joints.min(MAX_JOINTS);
    header(
        buf,
        MEASUREMENT_MAGIC,
        finger,
        n as u16,
        sample.seq,
        sample.applied,
    );
    let mut at = HEADER;
    put(buf, &mut at, &m.q[..n]);
    put(buf, &mut at, &m.x[..n + 1]);
    put(buf, &mut at, &m.x_dot[..n + 1]);
    put(buf, &mut at, &m.f[..n + 1]);
    at
}

/// Decodes a measurement datagram: (finger, sample), or `None` for anything malformed.
pub fn decode_measurement(buf: &[u8]) -> Option<(usize, Sample)> {
    let (magic, finger, n, seq, applied) = parse_header(buf)?;
    if magic != MEASUREMENT_MAGIC || buf.len() != measurement_size(n) {
        return None;
    }
    let mut m = Measurement::zeroed(n);
    let mut at = HEADER;
    let ok = take(buf, &mut at, &mut m.q[..n])
        & take(buf, &mut at, &mut m.x[..n + 1])
        & take(buf, &mut at, &mut m.x_dot[..n + 1])
        & take(buf, &mut at, &mut m.f[..n + 1]);
    ok.then_some((
        finger,
        Sample {
            seq,
            applied,
            measurement: m,
        },
    ))
}

/// Encodes finger `finger`'s command (loop sequence number `seq`); returns the length.
pub fn encode_command(
    buf: &mut [u8; MAX_DATAGRAM],
    finger: u16,
    seq: u64,
    command: &Command,
) -> usize {
    let x_d = command.x_d();
    let n = x_d.len().saturating_sub(1).clamp(1, MAX_JOINTS);
    header(buf, COMMAND_MAGIC, finger, n as u16, seq, 0);
    let mut at = HEADER;
    put(buf, &mut at, &x_d[..n + 1]);
    at
}

/// Decodes a command datagram: (finger, seq, x_d with its n + 1 entries in front), or `None`.
pub fn decode_command(buf: &[u8]) -> Option<(usize, u64, usize, [f64; MAX_TENDONS])> {
    let (magic, finger, n, seq, _) = parse_header(buf)?;
    if magic != COMMAND_MAGIC || buf.len() != command_size(n) {
        return None;
    }
    let mut x_d = [0.0; MAX_TENDONS];
    let mut at = HEADER;
    take(buf, &mut at, &mut x_d[..n + 1]).then_some((finger, seq, n, x_d))
}

/// The controller's end of the protocol: a non-blocking UDP socket that receives the
/// hand's measurements and sends it commands.
#[derive(Debug)]
pub struct UdpHandIo {
    socket: UdpSocket,
    peer: SocketAddr,
    joints: Vec<usize>,
    buf: [u8; MAX_DATAGRAM + 1],
    out: [u8; MAX_DATAGRAM],
    garbage: u64,
    received: u64,
}

impl UdpHandIo {
    /// Binds `local` and talks to `peer`; `joints[i]` is finger i's joint count (a datagram
    /// for another count is garbage).
    ///
    /// # Errors
    /// The socket could not be bound or made non-blocking.
    pub fn new(local: SocketAddr, peer: SocketAddr, joints: Vec<usize>) -> std::io::Result<Self> {
        let socket = UdpSocket::bind(local)?;
        socket.set_nonblocking(true)?;
        Ok(Self {
            socket,
            peer,
            joints,
            buf: [0; MAX_DATAGRAM + 1],
            out: [0; MAX_DATAGRAM],
            garbage: 0,
            received: 0,
        })
    }

    /// The bound address.
    ///
    /// # Errors
    /// As [`UdpSocket::local_addr`].
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// Sends the commands to `peer` from now on (e.g. once the hand has said where it
    /// listens).
    pub fn set_peer(&mut self, peer: SocketAddr) {
        self.peer = peer;
    }

    /// Datagrams received that were malformed (wrong size, magic, version, finger, joint
    /// count, or a non-finite number) and ignored.
    pub fn garbage(&self) -> u64 {
        self.garbage
    }

    /// Well-formed measurements received.
    pub fn received(&self) -> u64 {
        self.received
    }
}

impl HandIo for UdpHandIo {
    type Error = std::io::Error;

    fn read(&mut self, samples: &mut [Option<Sample>]) -> std::io::Result<()> {
        loop {
            match self.socket.recv(&mut self.buf) {
                Ok(len) => match decode_measurement(&self.buf[..len]) {
                    Some((finger, s))
                        if finger < samples.len()
                            && self.joints.get(finger) == Some(&s.measurement.joints) =>
                    {
                        self.received += 1;
                        // Keep the newest of those that arrived since the last read.
                        let newer = samples[finger].is_none_or(|old| s.seq > old.seq);
                        if newer {
                            samples[finger] = Some(s);
                        }
                    }
                    _ => self.garbage += 1,
                },
                Err(e) if e.kind() == ErrorKind::WouldBlock => return Ok(()),
                // A peer that is not up yet (ICMP port unreachable) is not an error here.
                Err(e) if e.kind() == ErrorKind::ConnectionRefused => return Ok(()),
                Err(e) => return Err(e),
            }
        }
    }

    fn write(&mut self, seq: u64, commands: &[Command]) -> std::io::Result<()> {
        for (i, c) in commands.iter().enumerate() {
            let len = encode_command(&mut self.out, i as u16, seq, c);
            match self.socket.send_to(&self.out[..len], self.peer) {
                Ok(_) => {}
                Err(e)
                    if matches!(
                        e.kind(),
                        ErrorKind::WouldBlock | ErrorKind::ConnectionRefused
                    ) => {}
                Err(e) => return Err(e),
            }
        }
        Ok(())
    }
}
