//! Serial devices given as `PATH[:BAUD]`, opened with tokio-serial, read as lines.

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use thiserror::Error;
use tokio::io::{AsyncRead, AsyncReadExt};
use tokio_serial::SerialPortBuilderExt;

/// NMEA 0183's standard rate.
pub const DEFAULT_BAUD: u32 = 4800;
/// Longest line kept whole; anything longer is garbage (NMEA allows 82 characters).
pub const MAX_LINE_BYTES: usize = 512;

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

/// Splits a byte stream into lines ending in `\n`, keeping every byte: a line longer than
/// [`MAX_LINE_BYTES`] is cut into pieces rather than dropped, so the raw log stays complete.
pub struct LineReader<R> {
    inner: R,
    buf: Vec<u8>,
}

impl<R: AsyncRead + Unpin> LineReader<R> {
    pub fn new(inner: R) -> Self {
        Self {
            inner,
            buf: Vec::with_capacity(4096),
        }
    }

    /// Waits for data, then returns every complete line now available (at least one),
    /// or `Ok(None)` at end of stream (with any partial line returned first).
    pub async fn next_lines(&mut self) -> std::io::Result<Option<Vec<Vec<u8>>>> {
        let mut chunk = [0u8; 4096];
        loop {
            let lines = self.take_lines();
            if !lines.is_empty() {
                return Ok(Some(lines));
            }
            let n = self.inner.read(&mut chunk).await?;
            if n == 0 {
                if self.buf.is_empty() {
                    return Ok(None);
                }
                return Ok(Some(vec![std::mem::take(&mut self.buf)]));
            }
            self.buf.extend_from_slice(&chunk[..n]);
        }
    }

    fn take_lines(&mut self) -> Vec<Vec<u8>> {
        let mut lines = Vec::new();
        let mut start = 0;
        while let Some(pos) = self.buf[start..].iter().position(|&b| b == b'\n') {
            let end = start + pos + 1;
            lines.push(self.buf[start..end].to_vec());
            start = end;
        }
        // An over-long run without a newline is emitted as a piece of its own.
        while self.buf.len() - start > MAX_LINE_BYTES {
            lines.push(self.buf[start..start + MAX_LINE_BYTES].to_vec());
            start += MAX_LINE_BYTES;
        }
        self.buf.drain(..start);
        lines
    }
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

    #[tokio::test]
    async fn lines_are_split_and_no_byte_is_lost() {
        let mut input: Vec<u8> = b"$A*00\r\n$B*00\r\npartial".to_vec();
        input.extend(std::iter::repeat_n(b'x', 1200));
        let mut r = LineReader::new(&input[..]);
        let mut all = Vec::new();
        while let Some(lines) = r.next_lines().await.unwrap() {
            assert!(lines.iter().all(|l| l.len() <= MAX_LINE_BYTES));
            all.extend(lines);
        }
        assert_eq!(all[0], b"$A*00\r\n");
        assert_eq!(all[1], b"$B*00\r\n");
        assert_eq!(all.concat(), input);
    }
}
