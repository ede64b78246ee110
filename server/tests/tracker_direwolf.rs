//! Real Direwolf as the APRS receiver: `gen_packets` (Direwolf's own tool) modulates NS-95
//! position packets as 1200 baud AFSK audio, Direwolf demodulates that audio from its stdin
//! and serves the frames on its KISS TCP port, and a real `homeward` connected there with
//! `--tracker kiss-tcp:` stores them and puts them on the live WebSocket. Skipped (and says
//! so) where Direwolf is not installed; `scripts/setup.sh` installs it.

mod support;

use std::io::Write;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use homeward_wire::LinkHealth;
use support::{live_fixes_until, ns95_packets, track, wait_for, Server};

fn installed(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

fn free_tcp_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// Ends Direwolf when the test does, however it ends.
struct Direwolf(Child);

impl Drop for Direwolf {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// `packets` as `SRC>DEST:info` (the path dropped: APRS-IS's q-constructs are no radio
/// path), modulated by `gen_packets` into a WAV file.
fn modulate(dir: &std::path::Path, packets: &[String]) -> Vec<u8> {
    let text: String = packets
        .iter()
        .map(|p| {
            let (head, info) = p.split_once(':').unwrap();
            let (src, rest) = head.split_once('>').unwrap();
            let dest = rest.split(',').next().unwrap();
            format!("{src}>{dest}:{}\n", info.trim_end())
        })
        .collect();
    let (input, wav) = (dir.join("packets.txt"), dir.join("packets.wav"));
    std::fs::write(&input, text).unwrap();
    let out = Command::new("gen_packets")
        .arg("-o")
        .arg(&wav)
        .arg(&input)
        .output()
        .expect("run gen_packets");
    assert!(out.status.success(), "gen_packets: {out:?}");
    std::fs::read(&wav).unwrap()
}

#[tokio::test(flavor = "multi_thread")]
async fn packets_demodulated_by_real_direwolf_reach_the_store_and_the_live_stream() {
    if !installed("direwolf") || !installed("gen_packets") {
        eprintln!("SKIPPED: direwolf is not installed (Debian package direwolf; scripts/setup.sh installs it)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let packets = ns95_packets("W3EAX-10", 5);
    let audio = modulate(dir.path(), &packets);

    let kiss_port = free_tcp_port();
    let conf = dir.path().join("direwolf.conf");
    std::fs::write(
        &conf,
        format!("ADEVICE stdin null\nARATE 44100\nCHANNEL 0\nMODEM 1200\nKISSPORT {kiss_port}\nAGWPORT 0\n"),
    )
    .unwrap();
    // Audio comes on stdin (`-`); it is written only once homeward listens on the KISS port,
    // and stdin stays open until then (Direwolf exits at its end).
    let mut direwolf = Direwolf(
        Command::new("direwolf")
            .arg("-c")
            .arg(&conf)
            .args(["-t", "0", "-r", "44100", "-"])
            .current_dir(dir.path())
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start direwolf"),
    );
    let server = Server::start(
        dir.path(),
        &[
            "--tracker",
            &format!("kiss-tcp:127.0.0.1:{kiss_port}"),
            "--callsign",
            "W3EAX-10",
        ],
    );
    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();
    let kiss_connected = || async {
        let links: Vec<LinkHealth> = server.get_json("/api/links").await?;
        links
            .into_iter()
            .find(|l| l.link == "aprs-kiss" && l.connected)
            .map(|_| ())
    };
    wait_for(
        Duration::from_secs(30),
        "homeward on Direwolf's KISS port",
        kiss_connected,
    )
    .await;

    let mut stdin = direwolf.0.stdin.take().unwrap();
    stdin.write_all(&audio).unwrap();
    stdin.flush().unwrap();

    let (flight, got) = live_fixes_until(&mut ws, None, |got| {
        got.values().map(Vec::len).sum::<usize>() >= packets.len()
    })
    .await;
    let live = &got["W3EAX-10"];
    assert_eq!(got.len(), 1, "only the payload's fixes: {got:?}");
    drop(stdin);
    // The packets' own positions: 39°42.06'N 077°18.64'W at 9,017 ft first.
    assert!(
        (live[0].lat_deg - (39.0 + 42.06 / 60.0)).abs() < 1e-6,
        "{:?}",
        live[0]
    );
    assert!(
        (live[0].lon_deg + (77.0 + 18.64 / 60.0)).abs() < 1e-6,
        "{:?}",
        live[0]
    );
    assert!((live[0].alt_m.unwrap() - 9017.0 * 0.3048).abs() < 0.01);
    // Compared in time order: an APRS `HHMMSSh` time is dated within 12 h of its arrival,
    // so these recorded packets can straddle midnight, and then arrival and time orders
    // differ (between 02:40 and 03:01 UTC for these).
    let by_time = |v: &[homeward_wire::Fix]| {
        let mut v = v.to_vec();
        v.sort_by_key(|f| f.time_ms);
        v
    };
    let stored = track(&server, flight, "W3EAX-10").await;
    assert_eq!(
        by_time(&stored),
        by_time(live),
        "what went live is what is stored"
    );
    let links: Vec<LinkHealth> = server.get_json("/api/links").await.unwrap();
    let kiss = links.iter().find(|l| l.link == "aprs-kiss").unwrap();
    assert_eq!(kiss.records, packets.len() as u64, "{kiss:?}");
}
