//! `homeward vehicle setup-signing`: the bench step of MAVLink signing (issue 16 item 8). It
//! hands the autopilot the ground station's key (`data/signing.key`) with SETUP_SIGNING over
//! the wired link, then checks that the vehicle obeys a signed command and ignores the same
//! command unsigned, so the operator leaves the bench knowing the radio cannot command it.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{bail, ensure, Context};
use clap::{Args, Subcommand};
use homeward_firmware::mavlink::msg::{
    crc_extra, CommandAck, CommandLong, Heartbeat, SetupSigning, StatusText, MAV_CMD_DO_SET_RELAY,
    MAV_RESULT_ACCEPTED,
};
use homeward_firmware::mavlink::{FrameParser, FrameWriter, Message, RxFrame, MAX_FRAME};
use homeward_firmware::phase::Phase;
use tokio::io::{AsyncReadExt, AsyncWriteExt};

use crate::links::serial::{self, SerialSpec};
use crate::mission::{GCS_COMPONENT_ID, GCS_SYSTEM_ID};
use crate::signing::Signer;

#[derive(Debug, Subcommand)]
pub enum VehicleCommand {
    /// Set the key of DATA_DIR/signing.key into the autopilot over its cable (in PRELAUNCH,
    /// before first flight; created if the folder has none), then check that the vehicle
    /// obeys a signed command and ignores an unsigned one.
    SetupSigning(SetupSigningArgs),
}

#[derive(Debug, Args)]
pub struct SetupSigningArgs {
    /// The autopilot's serial device: the wired link (FTDI cable), not the radio.
    #[arg(long)]
    pub device: PathBuf,
    /// Its baud rate.
    #[arg(long, default_value_t = 57_600)]
    pub baud: u32,
    /// Folder with the ground station's signing key.
    #[arg(long, env = "HOMEWARD_DATA_DIR", default_value = "data")]
    pub data_dir: PathBuf,
}

pub fn run(cmd: VehicleCommand) -> anyhow::Result<()> {
    let runtime = tokio::runtime::Runtime::new().context("cannot start the async runtime")?;
    match cmd {
        VehicleCommand::SetupSigning(a) => runtime.block_on(setup_signing(a)),
    }
}

/// How long the vehicle has to answer one request; each is sent up to `ATTEMPTS` times.
const ANSWER_WAIT: Duration = Duration::from_millis(1500);
const ATTEMPTS: usize = 3;
/// The vehicle sends a HEARTBEAT every second.
const HEARTBEAT_WAIT: Duration = Duration::from_secs(3);

/// DO_SET_RELAY 0 (cut-down) off: obeyed in PRELAUNCH only and changes nothing there (the
/// relay is off), so it can prove a signed command is obeyed without moving anything.
fn harmless_command() -> CommandLong {
    CommandLong {
        command: MAV_CMD_DO_SET_RELAY,
        target_system: homeward_firmware::mavlink::SYSTEM_ID,
        target_component: homeward_firmware::mavlink::COMPONENT_ID,
        ..Default::default()
    }
}

async fn setup_signing(a: SetupSigningArgs) -> anyhow::Result<()> {
    let (signer, created) = Signer::load_or_create(&a.data_dir)?;
    let key_path = a.data_dir.join(crate::signing::KEY_FILE);
    if created {
        println!("new signing key in {}", key_path.display());
    }
    let spec = SerialSpec {
        path: a.device.clone(),
        baud: a.baud,
    };
    let port = serial::open(&spec).with_context(|| format!("cannot open {spec}"))?;
    let mut link = BenchLink {
        port,
        parser: FrameParser::new(),
        writer: FrameWriter::new(GCS_SYSTEM_ID, GCS_COMPONENT_ID),
        signer,
    };

    let heartbeat = link
        .answer(HEARTBEAT_WAIT, |f| f.decode::<Heartbeat>())
        .await?
        .with_context(|| {
            format!(
                "{spec}: no HEARTBEAT in {} s: check that the autopilot is powered and runs \
                 Homeward's firmware, and the baud rate (57600 for the APM)",
                HEARTBEAT_WAIT.as_secs()
            )
        })?;
    // custom_mode: the phase in bits 0-7 (the terminal guidance stage above it).
    let phase = Phase::from_u8((heartbeat.custom_mode & 0xFF) as u8);
    ensure!(
        phase == Some(Phase::Prelaunch),
        "the vehicle is in {}: its key can be set only in PRELAUNCH, before first flight",
        phase.map_or("an unknown phase", Phase::name)
    );

    // Signed: a vehicle with no key takes SETUP_SIGNING as it comes, one holding this key
    // takes it as a rotation to the same key, one holding another key drops it unanswered.
    let mut answer = None;
    for _ in 0..ATTEMPTS {
        let setup = SetupSigning {
            initial_timestamp: link.signer.next_timestamp(),
            target_system: homeward_firmware::mavlink::SYSTEM_ID,
            target_component: homeward_firmware::mavlink::COMPONENT_ID,
            secret_key: *link.signer.key(),
        };
        link.send_signed(&setup).await?;
        answer = link.answer(ANSWER_WAIT, signing_text).await?;
        if answer.is_some() {
            break;
        }
    }
    match answer.as_deref() {
        Some("SIGNING KEY SET") => {}
        Some(text) => bail!("the vehicle answered {text:?}: it keeps the key it has"),
        None => bail!(
            "the vehicle did not answer SETUP_SIGNING: it holds another key (set from another \
             data folder), which only that key can replace; use that folder's signing.key"
        ),
    }

    // Unsigned first: a vehicle that obeyed it would not be protected at all.
    link.send_unsigned(&harmless_command()).await?;
    if let Some(result) = link.answer(ANSWER_WAIT, relay_ack).await? {
        bail!("the vehicle obeyed an unsigned command (result {result}): signing is not enforced");
    }
    let mut result = None;
    for _ in 0..ATTEMPTS {
        link.send_signed(&harmless_command()).await?;
        result = link.answer(ANSWER_WAIT, relay_ack).await?;
        if result.is_some() {
            break;
        }
    }
    match result {
        Some(MAV_RESULT_ACCEPTED) => {}
        Some(r) => bail!("the vehicle refused the signed check command (result {r})"),
        None => bail!("the key was set but the vehicle did not answer a signed command"),
    }
    println!(
        "signing key of {} set in the vehicle on {spec}: a signed command was obeyed, the same \
         command unsigned was ignored",
        key_path.display()
    );
    Ok(())
}

/// The text of a STATUSTEXT answering SETUP_SIGNING.
fn signing_text(f: &RxFrame) -> Option<String> {
    let t = f.decode::<StatusText>()?;
    let text: String = t
        .text
        .iter()
        .take_while(|&&c| c != 0)
        .map(|&c| char::from(c))
        .collect();
    text.starts_with("SIGNING KEY").then_some(text)
}

/// The result of a COMMAND_ACK for DO_SET_RELAY.
fn relay_ack(f: &RxFrame) -> Option<u8> {
    f.decode::<CommandAck>()
        .filter(|a| a.command == MAV_CMD_DO_SET_RELAY)
        .map(|a| a.result)
}

/// The wired link to the vehicle while at the bench.
struct BenchLink {
    port: tokio_serial::SerialStream,
    parser: FrameParser,
    writer: FrameWriter,
    signer: Signer,
}

impl BenchLink {
    async fn send_signed<M: Message>(&mut self, m: &M) -> anyhow::Result<()> {
        let frame = self.signer.frame(&mut self.writer, m);
        self.write(&frame).await
    }

    async fn send_unsigned<M: Message>(&mut self, m: &M) -> anyhow::Result<()> {
        let mut buf = [0u8; MAX_FRAME];
        let n = self.writer.write(m, &mut buf);
        self.write(&buf[..n]).await
    }

    async fn write(&mut self, frame: &[u8]) -> anyhow::Result<()> {
        self.port
            .write_all(frame)
            .await
            .context("cannot write to the vehicle's link")
    }

    /// The first frame within `wait` that `pick` takes, or None.
    async fn answer<T>(
        &mut self,
        wait: Duration,
        pick: impl Fn(&RxFrame) -> Option<T>,
    ) -> anyhow::Result<Option<T>> {
        let deadline = tokio::time::Instant::now() + wait;
        let mut buf = [0u8; 512];
        loop {
            let n = match tokio::time::timeout_at(deadline, self.port.read(&mut buf)).await {
                Err(_) => return Ok(None),
                Ok(Ok(0)) => bail!("the vehicle's link closed"),
                Ok(Ok(n)) => n,
                Ok(Err(e)) => return Err(e).context("cannot read the vehicle's link"),
            };
            for &b in &buf[..n] {
                if let Some(Ok(frame)) = self.parser.push(b, crc_extra) {
                    if let Some(t) = pick(&frame) {
                        return Ok(Some(t));
                    }
                }
            }
        }
    }
}
