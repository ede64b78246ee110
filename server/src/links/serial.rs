//! Serial devices given as `PATH[:BAUD]`, opened with tokio-serial, read as lines.

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use thiserror::Error;
use tokio_serial::SerialPortBuilderExt;

/// NMEA 0183's standard rate.
pub const DEFAULT_BAUD: u32 = 4800;

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SerialSpec {
    pub path: PathBuf,
    pub baud: u32,
}

#[derive(Debug, Error, PartialEq, Eq)]
pub enum SerialSpecError {
    #[error("serial device is empty: expected PATH[:BAUD], e.g. /dev/ttyUSB0:9600")]
    Empty,
    #[error("baud rate {0:?} is not a positive whole number: expected PATH[:BAUD], e.g. /dev/ttyUSB0:9600")]
    BadBaud(String),
}

impl FromStr for SerialSpec {
    type Err = SerialSpecError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.is_empty() {
            return Err(SerialSpecError::Empty);
        }
        // Only a trailing ":digits" is a baud rate, so paths containing ':' still work.
        match s.rsplit_once(':') {
            Some((path, baud)) if !path.is_empty() && !baud.is_empty() && !baud.contains('/') => {
                let baud: u32 = baud
                    .parse()
                    .ok()
                    .filter(|b| *b > 0)
                    .ok_or_else(|| SerialSpecError::BadBaud(baud.into()))?;
                Ok(Self {
                    path: path.into(),
                    baud,
                })
            }
            _ => Ok(Self {
                path: s.into(),
                baud: DEFAULT_BAUD,
            }),
        }
    }
}

impl fmt::Display for SerialSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.path.display(), self.baud)
    }
}

/// Opens the device 8N1 without flow control.
pub fn open(spec: &SerialSpec) -> std::io::Result<tokio_serial::SerialStream> {
    tokio_serial::new(spec.path.to_string_lossy(), spec.baud)
        .data_bits(tokio_serial::DataBits::Eight)
        .parity(tokio_serial::Parity::None)
        .stop_bits(tokio_serial::StopBits::One)
        .flow_control(tokio_serial::FlowControl::None)
        .open_native_async()
        .map_err(std::io::Error::other)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn device_spec_takes_an_optional_baud_rate() {
        assert_eq!(
            "/dev/ttyUSB0:9600".parse::<SerialSpec>().unwrap(),
            SerialSpec {
                path: "/dev/ttyUSB0".into(),
                baud: 9600
            }
        );
        assert_eq!(
            "/dev/pts/3".parse::<SerialSpec>().unwrap().baud,
            DEFAULT_BAUD
        );
        assert_eq!(
            "/dev/ttyUSB0:fast".parse::<SerialSpec>(),
            Err(SerialSpecError::BadBaud("fast".into()))
        );
        assert_eq!("".parse::<SerialSpec>(), Err(SerialSpecError::Empty));
    }
}
