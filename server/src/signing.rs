//! MAVLink 2 signing of what the ground station sends the autopilot. The 32-byte key is
//! generated at first start into the data folder (`signing.key`, hex, mode 0600) like the
//! access token, and set into the vehicle at the bench with SETUP_SIGNING over the cable while
//! it is in PRELAUNCH and has no key yet (see firmware/README.md).

use std::path::Path;
use std::sync::{Arc, Mutex};

use anyhow::Context;
use homeward_firmware::mavlink::frame::MAX_SIGNED_FRAME;
use homeward_firmware::mavlink::{FrameWriter, Message};

pub const KEY_FILE: &str = "signing.key";
/// Our link id in the signature block.
pub const LINK_ID: u8 = 1;
/// 1 January 2015 UTC, MAVLink's signing epoch, in Unix seconds.
const EPOCH_2015_S: u64 = 1_420_070_400;

/// The key and the timestamp of the last frame signed with it.
#[derive(Clone)]
pub struct Signer {
    key: [u8; 32],
    last_ts: Arc<Mutex<u64>>,
}

impl Signer {
    pub fn new(key: [u8; 32]) -> Self {
        Signer {
            key,
            last_ts: Arc::new(Mutex::new(0)),
        }
    }

    /// Loads the key of `data_dir`, creating one if there is none; `true` when created.
    pub fn load_or_create(data_dir: &Path) -> anyhow::Result<(Signer, bool)> {
        let path = data_dir.join(KEY_FILE);
        if let Ok(text) = std::fs::read_to_string(&path) {
            let key = parse_key(text.trim())
                .with_context(|| format!("{} is not 64 hex digits", path.display()))?;
            return Ok((Signer::new(key), false));
        }
        let mut key = [0u8; 32];
        getrandom::fill(&mut key)
            .map_err(|e| anyhow::anyhow!("no random source for the signing key: {e}"))?;
        write_private(&path, &format!("{}\n", hex(&key)))?;
        Ok((Signer::new(key), true))
    }

    pub fn key(&self) -> &[u8; 32] {
        &self.key
    }

    /// The next timestamp: 10 µs units since 2015, and always above the previous one.
    pub fn next_timestamp(&self) -> u64 {
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_micros() as u64 / 10)
            .unwrap_or(0)
            .saturating_sub(EPOCH_2015_S * 100_000);
        let mut last = self.last_ts.lock().unwrap_or_else(|p| p.into_inner());
        *last = now.max(*last + 1);
        *last
    }

    /// Frames and signs `m`.
    pub fn frame<M: Message>(&self, w: &mut FrameWriter, m: &M) -> Vec<u8> {
        let mut buf = [0u8; MAX_SIGNED_FRAME];
        let n = w.write_signed(m, &self.key, LINK_ID, self.next_timestamp(), &mut buf);
        buf[..n].to_vec()
    }
}

pub fn parse_key(text: &str) -> Option<[u8; 32]> {
    if text.len() != 64 || !text.is_ascii() {
        return None;
    }
    let mut key = [0u8; 32];
    for (i, k) in key.iter_mut().enumerate() {
        *k = u8::from_str_radix(&text[2 * i..2 * i + 2], 16).ok()?;
    }
    Some(key)
}

pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Writes a secret readable by its owner only.
pub fn write_private(path: &Path, text: &str) -> anyhow::Result<()> {
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o600))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use homeward_firmware::mavlink::msg::{crc_extra, CommandLong};
    use homeward_firmware::mavlink::FrameParser;

    #[test]
    fn the_key_is_created_once_private_and_reloaded() {
        let dir = tempfile::tempdir().unwrap();
        let (a, created) = Signer::load_or_create(dir.path()).unwrap();
        assert!(created);
        let (b, created) = Signer::load_or_create(dir.path()).unwrap();
        assert!(!created);
        assert_eq!(a.key(), b.key());
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(dir.path().join(KEY_FILE))
                .unwrap()
                .permissions();
            assert_eq!(mode.mode() & 0o777, 0o600);
        }
    }

    #[test]
    fn signed_frames_carry_growing_timestamps_of_the_current_time() {
        let s = Signer::new([7; 32]);
        let mut w = FrameWriter::new(255, 190);
        let mut p = FrameParser::new();
        let mut last = 0;
        for _ in 0..3 {
            let bytes = s.frame(&mut w, &CommandLong::default());
            let f = bytes
                .iter()
                .filter_map(|&b| p.push(b, crc_extra))
                .last()
                .unwrap()
                .unwrap();
            assert!(f.signed());
            assert_eq!(f.signature[0], LINK_ID);
            let mut ts = [0u8; 8];
            ts[..6].copy_from_slice(&f.signature[1..7]);
            let ts = u64::from_le_bytes(ts);
            assert!(ts > last);
            last = ts;
        }
        // 2026 is some 11 years of 10 µs units after 2015.
        let years = last as f64 / 100_000.0 / 86_400.0 / 365.25;
        assert!((10.0..30.0).contains(&years), "{years}");
    }
}
