//! A client of Monado's remote driver (`P_OVERRIDE_ACTIVE_CONFIG=remote`): head and
//! controller poses and buttons scripted over loopback, the wire format of
//! `../shared/xr/runtime/remote_drive.py` (`struct r_remote_data`, 376 bytes).

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use nalgebra::Isometry3;

const SIZE: usize = 376;
const HEAD_CENTER: usize = 104;
const LEFT: usize = 136;
const RIGHT: usize = 256;
// Offsets inside one controller's block.
const POSE: usize = 0;
const TRIGGER_VALUE: usize = 72;
const SQUEEZE_VALUE: usize = 76;
const THUMBSTICK: usize = 84;
const ACTIVE: usize = 105;
const A_CLICK: usize = 108;
const B_CLICK: usize = 110;
const TRIGGER_CLICK: usize = 112;
const TRIGGER_TOUCH: usize = 113;

/// Which controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Left.
    Left,
    /// Right.
    Right,
}

impl Side {
    fn base(self) -> usize {
        match self {
            Side::Left => LEFT,
            Side::Right => RIGHT,
        }
    }
}

/// The connection and the state it sends (every packet replaces the whole state).
pub struct Remote {
    stream: TcpStream,
    state: Vec<u8>,
}

impl Remote {
    /// Connects to the hub on 127.0.0.1:`port` (retrying while the runtime starts).
    pub fn connect(port: u16) -> Remote {
        let deadline = Instant::now() + Duration::from_secs(10);
        let mut stream = loop {
            match TcpStream::connect(("127.0.0.1", port)) {
                Ok(s) => break s,
                Err(e) if Instant::now() < deadline => {
                    let _ = e;
                    std::thread::sleep(Duration::from_millis(50));
                }
                Err(e) => panic!("the remote driver does not listen on {port}: {e}"),
            }
        };
        stream
            .set_read_timeout(Some(Duration::from_secs(5)))
            .unwrap();
        let mut reset = vec![0u8; SIZE];
        stream
            .read_exact(&mut reset)
            .expect("the hub's reset packet");
        let mut latest = vec![0u8; SIZE];
        stream
            .read_exact(&mut latest)
            .expect("the hub's latest packet");
        latest[..8].copy_from_slice(b"mndrmt3\0");
        let mut r = Remote {
            stream,
            state: latest,
        };
        for side in [Side::Left, Side::Right] {
            r.state[side.base() + ACTIVE] = 1;
        }
        r
    }

    fn put_pose(&mut self, at: usize, pose: &Isometry3<f64>) {
        let q = pose.rotation.coords;
        let t = pose.translation.vector;
        for (i, v) in [q.x, q.y, q.z, q.w, t.x, t.y, t.z].iter().enumerate() {
            let b = (*v as f32).to_le_bytes();
            self.state[at + 4 * i..at + 4 * i + 4].copy_from_slice(&b);
        }
    }

    fn put_f32(&mut self, at: usize, v: f32) {
        self.state[at..at + 4].copy_from_slice(&v.to_le_bytes());
    }

    /// The head's pose (stage, y up).
    pub fn head(&mut self, pose: &Isometry3<f64>) -> &mut Self {
        self.put_pose(HEAD_CENTER, pose);
        self
    }

    /// A controller's pose (stage, y up).
    pub fn pose(&mut self, side: Side, pose: &Isometry3<f64>) -> &mut Self {
        self.put_pose(side.base() + POSE, pose);
        self
    }

    /// A controller's trigger (value, click and touch together).
    pub fn trigger(&mut self, side: Side, pressed: bool) -> &mut Self {
        let b = side.base();
        self.put_f32(b + TRIGGER_VALUE, if pressed { 1.0 } else { 0.0 });
        self.state[b + TRIGGER_CLICK] = pressed as u8;
        self.state[b + TRIGGER_TOUCH] = pressed as u8;
        self
    }

    /// A controller's squeeze value.
    pub fn squeeze(&mut self, side: Side, value: f32) -> &mut Self {
        self.put_f32(side.base() + SQUEEZE_VALUE, value);
        self
    }

    /// A controller's thumbstick.
    pub fn thumbstick(&mut self, side: Side, x: f32, y: f32) -> &mut Self {
        let b = side.base() + THUMBSTICK;
        self.put_f32(b, x);
        self.put_f32(b + 4, y);
        self
    }

    /// The A button (right; X on the left controller).
    pub fn a(&mut self, side: Side, pressed: bool) -> &mut Self {
        self.state[side.base() + A_CLICK] = pressed as u8;
        self
    }

    /// The B button (right; Y on the left controller).
    pub fn b(&mut self, side: Side, pressed: bool) -> &mut Self {
        self.state[side.base() + B_CLICK] = pressed as u8;
        self
    }

    /// Sends the state.
    pub fn send(&mut self) {
        self.stream
            .write_all(&self.state)
            .expect("sending to the remote driver");
    }
}
