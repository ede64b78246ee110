//! Every tracker input through its real transport into a real server process and out on the
//! live WebSocket: KISS and TNC2 on pseudo-terminals, KISS over TCP (a socket standing in
//! for Direwolf), APRS-IS (a socket standing in for the server, reconnected to), UKHAS on
//! a pseudo-terminal and over UDP, payload summaries over UDP, and the chase car from gpsd
//! (TCP) and from an NMEA receiver (pseudo-terminal). Packets are the real NS-95 and
//! LetFik2 captures.

mod support;

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use homeward_server::decode::aprs::{encode_ax25, parse_tnc2};
use homeward_server::decode::aprs_codec::kiss;
use homeward_wire::{FlightSources, LinkHealth};
use support::{epoch, live_fixes_until, ns95_packets, shared_data, wait_for, FakeSerial, Server};
use tokio::io::{AsyncBufReadExt, AsyncWriteExt, BufReader};
use tokio::net::{TcpListener, TcpStream};

/// `n` LetFik2 sentences from above 10 km.
fn letfik2_sentences(n: usize) -> Vec<String> {
    std::fs::read_to_string(shared_data().join("ukhas/LetFik2_HabHub_data.txt"))
        .unwrap()
        .lines()
        .filter_map(|l| l.split('"').nth(1))
        .filter(|s| s.split(',').nth(4).and_then(|a| a.parse::<f64>().ok()) > Some(10_000.0))
        .take(n)
        .map(str::to_string)
        .collect()
}

fn free_udp_port() -> u16 {
    std::net::UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// Sends datagrams from another thread every 200 ms until dropped: the server may not be
/// listening yet when the first goes out.
struct Resender(Arc<AtomicBool>);

impl Resender {
    fn start(port: u16, datagrams: Vec<String>) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let udp = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
        std::thread::spawn(move || {
            while !flag.load(Ordering::Relaxed) {
                for d in &datagrams {
                    let _ = udp.send_to(d.as_bytes(), ("127.0.0.1", port));
                }
                std::thread::sleep(Duration::from_millis(200));
            }
        });
        Self(stop)
    }
}

impl Drop for Resender {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

async fn links(server: &Server) -> BTreeMap<String, LinkHealth> {
    reqwest::get(server.url("/api/links"))
        .await
        .unwrap()
        .json::<Vec<LinkHealth>>()
        .await
        .unwrap()
        .into_iter()
        .map(|h| (h.link.clone(), h))
        .collect()
}

/// Accepts one connection and reads its first line (a login or a watch request).
async fn accept_with_hello(listener: &TcpListener) -> (BufReader<TcpStream>, String) {
    let (sock, _) = tokio::time::timeout(Duration::from_secs(20), listener.accept())
        .await
        .expect("the server connects")
        .unwrap();
    let mut sock = BufReader::new(sock);
    let mut hello = String::new();
    sock.read_line(&mut hello).await.unwrap();
    (sock, hello)
}

#[tokio::test(flavor = "multi_thread")]
async fn kiss_serial_aprs_is_ukhas_serial_payload_summary_and_gpsd_reach_the_live_stream() {
    let dir = tempfile::tempdir().unwrap();
    let mut kiss_tnc = FakeSerial::new();
    let mut gateway = FakeSerial::new();
    let summary_port = free_udp_port();
    let aprs_is = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let gpsd = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let server = Server::start(
        dir.path(),
        &[
            "--tracker",
            &format!("kiss:{}:9600", kiss_tnc.path),
            "--tracker",
            &format!("ukhas:{}:9600", gateway.path),
            "--tracker",
            &format!("payload-summary:127.0.0.1:{summary_port}"),
            "--aprs-is",
            &aprs_is.local_addr().unwrap().to_string(),
            "--chase",
            &format!("gpsd:{}", gpsd.local_addr().unwrap()),
            "--callsign",
            "W3EAX-10,W3EAX-11,LetFik2,HORUS-V2",
            // Callsigns are case-insensitive: this is W3EAX-11.
            "--primary",
            "w3eax-11",
        ],
    );
    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();

    // A KISS TNC on a serial port hears W3EAX-10 (and one frame of noise).
    for p in ns95_packets("W3EAX-10", 3) {
        kiss_tnc.write(&kiss::encode(&encode_ax25(
            &parse_tnc2(p.as_bytes()).unwrap(),
        )));
    }
    kiss_tnc.write(&kiss::encode(b"\x01\x02\x03"));
    // A LoRa gateway prints LetFik2's sentences.
    for s in letfik2_sentences(3) {
        gateway.write(format!("{s}\r\n").as_bytes());
    }
    // horusdemodlib sends payload summaries.
    let summary = r#"{"type": "PAYLOAD_SUMMARY", "callsign": "HORUS-V2", "latitude": -34.9, "longitude": 138.5, "altitude": 10231, "speed": 36.0, "heading": 90, "comment": "Horus Binary"}"#;
    let resend = Resender::start(summary_port, vec![summary.into()]);
    // APRS-IS: the server logs in filtered to its payloads, gets W3EAX-11 and a bad packet,
    // and is dropped; it must come back.
    let (mut is, login) = accept_with_hello(&aprs_is).await;
    assert!(login.starts_with("user N0CALL pass -1 "), "{login}");
    assert!(
        login.contains("filter b/W3EAX-10/W3EAX-11/LetFik2/HORUS-V2"),
        "{login}"
    );
    is.write_all(b"# aprsc 2.1.14\r\n").await.unwrap();
    for p in ns95_packets("W3EAX-11", 3) {
        is.write_all(format!("{p}\r\n").as_bytes()).await.unwrap();
    }
    is.write_all(b"W3EAX-11>APLIGA,TCPIP*,qAC,NINTH:!3969.13N/07730.53W-/A=018692\r\n")
        .await
        .unwrap();
    // gpsd: the server asks to watch, and gets a version banner and a 3D fix.
    let (mut gps, watch) = accept_with_hello(&gpsd).await;
    assert!(
        watch.starts_with("?WATCH={\"enable\":true,\"json\":true}"),
        "{watch}"
    );
    gps.write_all(b"{\"class\":\"VERSION\",\"release\":\"3.22\"}\n{\"class\":\"TPV\",\"mode\":3,\"lat\":39.70,\"lon\":-77.31,\"altMSL\":250.0,\"track\":45.0,\"speed\":15.0}\n")
        .await
        .unwrap();

    let (flight, got) = live_fixes_until(&mut ws, None, |got| {
        ["W3EAX-10", "W3EAX-11", "LetFik2", "HORUS-V2", "chase"]
            .iter()
            .all(|w| got.contains_key(*w))
    })
    .await;
    assert!((got["W3EAX-10"][0].lat_deg - (39.0 + 42.06 / 60.0)).abs() < 1e-6);
    assert!((got["LetFik2"][0].alt_m.unwrap()) > 10_000.0);
    assert!((got["HORUS-V2"][0].speed_mps.unwrap() - 10.0).abs() < 1e-9);
    assert_eq!(got["chase"][0].alt_m, Some(250.0));

    // Two trackers on one balloon, cross-checked against the server's primary (W3EAX-10
    // has more fixes: 3, W3EAX-11's second packet is a digipeated copy) unless asked for
    // another, by a name in any case.
    let sources_of = |query: &'static str| {
        let url = server.url(&format!("/api/flights/{flight}/sources{query}"));
        async move {
            let s: FlightSources = reqwest::get(url).await.unwrap().json().await.unwrap();
            s
        }
    };
    let asked = sources_of("?primary=w3eax-10").await;
    assert_eq!(asked.primary.as_ref().map(|p| p.as_str()), Some("W3EAX-10"));
    let sources = sources_of("").await;
    assert_eq!(
        sources.primary.as_ref().map(|p| p.as_str()),
        Some("W3EAX-11")
    );
    assert_eq!(
        support::track(&server, flight, "w3eax-10").await.len(),
        3,
        "a track asked for by its callsign in lower case"
    );
    let by_source: BTreeMap<_, _> = sources
        .sources
        .iter()
        .map(|s| (s.source.as_str(), s))
        .collect();
    assert_eq!(by_source["W3EAX-11"].distance_to_primary_m, None);
    let apart = by_source["W3EAX-10"].distance_to_primary_m.unwrap();
    assert!(apart < 5_000.0, "{apart} m");
    assert!(by_source["HORUS-V2"].distance_to_primary_m.unwrap() > 10_000_000.0);
    drop(is);
    let (_is, again) = accept_with_hello(&aprs_is).await;
    assert_eq!(again, login, "the same login after the reconnect");

    let health = wait_for(
        Duration::from_secs(10),
        "link health of every source",
        || async {
            let h = links(&server).await;
            let ok = h.get("aprs-is").is_some_and(|l| l.reconnects >= 1)
                && h.get("aprs-kiss")
                    .is_some_and(|l| l.rejected.get("bad_ax25") == Some(&1));
            ok.then_some(h)
        },
    )
    .await;
    for link in [
        "aprs-kiss",
        "aprs-is",
        "ukhas",
        "payload-summary",
        "chase-gpsd",
    ] {
        assert!(health[link].records > 0, "{link}: {:?}", health[link]);
    }
    assert_eq!(
        health["aprs-is"].rejected.get("minutes_out_of_range"),
        Some(&1)
    );
    assert!(health["payload-summary"].device.starts_with("udp://"));
    drop(resend);
}

#[tokio::test(flavor = "multi_thread")]
async fn tnc2_serial_kiss_over_tcp_ukhas_over_udp_and_an_nmea_chase_car_reach_the_live_stream() {
    let dir = tempfile::tempdir().unwrap();
    let mut tnc = FakeSerial::new();
    let mut car = FakeSerial::new();
    let direwolf = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let ukhas_port = free_udp_port();
    let server = Server::start(
        dir.path(),
        &[
            "--tracker",
            &format!("tnc2:{}", tnc.path),
            "--tracker",
            &format!("kiss-tcp:{}", direwolf.local_addr().unwrap()),
            "--tracker",
            &format!("ukhas-udp:127.0.0.1:{ukhas_port}"),
            "--chase",
            &car.path,
            "--callsign",
            "W3EAX-10",
            "--callsign",
            "W3EAX-11",
            "--callsign",
            "LetFik2",
        ],
    );
    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();

    for p in ns95_packets("W3EAX-11", 3) {
        tnc.write(format!("{p}\r\n").as_bytes());
    }
    // Direwolf's KISS port: the server connects and listens; frames come split across writes.
    let (mut dw, _) = tokio::time::timeout(Duration::from_secs(20), direwolf.accept())
        .await
        .expect("the server connects to the KISS port")
        .unwrap();
    let mut stream = Vec::new();
    for p in ns95_packets("W3EAX-10", 3) {
        stream.extend(kiss::encode(&encode_ax25(
            &parse_tnc2(p.as_bytes()).unwrap(),
        )));
    }
    for chunk in stream.chunks(17) {
        dw.write_all(chunk).await.unwrap();
        dw.flush().await.unwrap();
    }
    car.write(epoch("120000", 39.7, -77.3, 250.0).as_bytes());
    // One sentence a datagram, without a line break, as gateways send them.
    let resend = Resender::start(ukhas_port, letfik2_sentences(2));

    let (_, got) = live_fixes_until(&mut ws, None, |got| {
        ["W3EAX-10", "W3EAX-11", "LetFik2", "chase"]
            .iter()
            .all(|w| got.contains_key(*w))
    })
    .await;
    assert!(got["W3EAX-11"][0].alt_m.unwrap() > 700.0);
    assert!((got["chase"][0].lat_deg - 39.7).abs() < 1e-6);
    let health = links(&server).await;
    for link in ["aprs", "aprs-kiss", "ukhas", "chase"] {
        assert!(health[link].records > 0, "{link}: {:?}", health[link]);
    }
    drop(resend);
}
