//! `homeward wind fetch` against a local stand-in for NOAA's GRIB filter service that speaks
//! the same URL scheme and answers with real GFS GRIB2 messages (the 0.5° Florida file in
//! shared/data, cut into one file per forecast hour), then the server picking the run up.

mod support;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use axum::body::Body;
use axum::extract::{Query, State};
use axum::http::{header, HeaderMap, StatusCode};
use axum::response::Response;
use support::{FakeSerial, Server};

/// The real file's messages, grouped by forecast hour (GRIB2 section 4, template 4.0).
fn messages_by_hour() -> HashMap<u32, Vec<u8>> {
    let bytes =
        std::fs::read(support::shared_data().join("grib/gfs_0p50_2017_daytona_4times.grib2"))
            .expect("the GFS sample in shared/data");
    let mut out: HashMap<u32, Vec<u8>> = HashMap::new();
    let mut i = 0;
    while i + 16 <= bytes.len() && &bytes[i..i + 4] == b"GRIB" {
        let len = u64::from_be_bytes(bytes[i + 8..i + 16].try_into().unwrap()) as usize;
        let msg = &bytes[i..i + len];
        // Walk the sections to the first section 4; its octets 19–22 are the forecast time.
        let mut j = 16;
        let hour = loop {
            let slen = u32::from_be_bytes(msg[j..j + 4].try_into().unwrap()) as usize;
            if msg[j + 4] == 4 {
                break u32::from_be_bytes(msg[j + 18..j + 22].try_into().unwrap());
            }
            j += slen;
        };
        out.entry(hour).or_default().extend_from_slice(msg);
        i += len;
    }
    out
}

#[derive(Clone)]
struct Filter {
    hours: Arc<HashMap<u32, Vec<u8>>>,
    /// Responses that break off half way (a dropped link), then whole ones.
    breaks_left: Arc<AtomicUsize>,
    requests: Arc<AtomicUsize>,
    /// Requests that resumed with `Range: bytes=N-`.
    ranged: Arc<AtomicUsize>,
}

/// `GET /cgi-bin/filter_gfs_0p50.pl?dir=/gfs.20170424/06/atmos&file=gfs.t06z.pgrb2full.0p50.fFFF&…`
async fn filter(
    State(f): State<Filter>,
    Query(q): Query<HashMap<String, String>>,
    headers: HeaderMap,
) -> Response {
    f.requests.fetch_add(1, Ordering::SeqCst);
    let asked_levels = q
        .keys()
        .filter(|k| k.starts_with("lev_") && k.ends_with("_mb"))
        .count();
    let ok = q.get("dir").map(String::as_str) == Some("/gfs.20170424/06/atmos")
        && [
            "var_HGT",
            "var_UGRD",
            "var_VGRD",
            "subregion",
            "toplat",
            "bottomlat",
            "leftlon",
            "rightlon",
        ]
        .iter()
        .all(|k| q.contains_key(*k))
        && asked_levels >= 26;
    let hour = q
        .get("file")
        .and_then(|f| f.strip_prefix("gfs.t06z.pgrb2full.0p50.f"))
        .and_then(|h| h.parse::<u32>().ok());
    let Some(data) = hour.and_then(|h| f.hours.get(&h)).filter(|_| ok) else {
        return Response::builder()
            .status(StatusCode::NOT_FOUND)
            .body(Body::from("<html>data file is not present</html>"))
            .unwrap();
    };
    let from = headers
        .get(header::RANGE)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("bytes="))
        .and_then(|v| v.trim_end_matches('-').parse::<usize>().ok())
        .filter(|&n| n < data.len());
    let (status, body) = match from {
        Some(n) => {
            f.ranged.fetch_add(1, Ordering::SeqCst);
            (StatusCode::PARTIAL_CONTENT, data[n..].to_vec())
        }
        None => (StatusCode::OK, data.clone()),
    };
    let len = body.len();
    let broken = f
        .breaks_left
        .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| n.checked_sub(1))
        .is_ok();
    let body = if broken {
        let half = body[..len / 2].to_vec();
        // Half the file goes out (given time to leave), then the connection drops.
        use futures_util::StreamExt;
        let rest = futures_util::stream::once(async {
            tokio::time::sleep(Duration::from_millis(300)).await;
            Err(std::io::Error::other("link dropped"))
        });
        Body::from_stream(futures_util::stream::iter([Ok::<_, std::io::Error>(half)]).chain(rest))
    } else {
        Body::from(body)
    };
    Response::builder()
        .status(status)
        .header(header::CONTENT_LENGTH, len)
        .body(body)
        .unwrap()
}

async fn start_filter(breaks: usize) -> (String, Filter) {
    let f = Filter {
        hours: Arc::new(messages_by_hour()),
        breaks_left: Arc::new(AtomicUsize::new(breaks)),
        requests: Arc::new(AtomicUsize::new(0)),
        ranged: Arc::new(AtomicUsize::new(0)),
    };
    let app = axum::Router::new()
        .route("/cgi-bin/filter_gfs_0p50.pl", axum::routing::get(filter))
        .with_state(f.clone());
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let base = format!("http://{}", listener.local_addr().unwrap());
    tokio::spawn(async move { axum::serve(listener, app).await.unwrap() });
    (base, f)
}

fn fetch(base: &str, data_dir: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_homeward"))
        .args([
            "wind",
            "fetch",
            "--around",
            "28.6,-81.5",
            "--radius-km",
            "200",
        ])
        .args(["--resolution", "0p50", "--hours", "36-45", "--step-h", "3"])
        .args(["--base-url", base, "--data-dir"])
        .arg(data_dir)
        .args(extra)
        .output()
        .expect("run homeward wind fetch")
}

async fn config_forecast(server: &Server) -> Option<homeward_wire::ForecastInfo> {
    let c: homeward_wire::ConsoleConfig = server.get_json("/api/config").await?;
    c.forecast
}

/// The 2017-04-24 06Z run, fetched off the test's async workers.
async fn fetch_run(base: &str, data: &Path) -> std::process::Output {
    let (base, data) = (base.to_string(), data.to_path_buf());
    tokio::task::spawn_blocking(move || fetch(&base, &data, &["--run", "2017042406"]))
        .await
        .unwrap()
}

fn run_dir(data: &Path) -> PathBuf {
    data.join("wind").join("2017042406")
}

#[tokio::test(flavor = "multi_thread")]
async fn a_fetch_broken_off_resumes_and_the_running_server_takes_the_run_without_a_restart() {
    let (base, filter) = start_filter(1).await;
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let tracker = FakeSerial::new();
    let server = Server::start(&data, &["--tracker", &tracker.path]);
    assert_eq!(
        config_forecast(&server).await,
        None,
        "no forecast before the fetch"
    );

    // The first hour's download breaks off half way: the command says so, keeps the part,
    // and no run is complete.
    let first = fetch_run(&base, &data).await;
    assert!(!first.status.success());
    let err = String::from_utf8_lossy(&first.stderr);
    assert!(
        err.contains("broke off") && err.contains("again to resume"),
        "{err}"
    );
    assert!(run_dir(&data).join("f036.grib2.part").exists());
    assert!(!run_dir(&data).join("complete.json").exists());

    // Run again: the part is resumed with a Range request, every hour lands, the manifest last.
    let second = fetch_run(&base, &data).await;
    assert!(
        second.status.success(),
        "{}",
        String::from_utf8_lossy(&second.stderr)
    );
    let out = String::from_utf8_lossy(&second.stdout);
    assert!(
        out.contains("4 hours (4 downloaded, 0 already here)"),
        "{out}"
    );
    for h in ["f036", "f039", "f042", "f045"] {
        assert!(run_dir(&data).join(format!("{h}.grib2")).exists(), "{h}");
    }
    assert!(!run_dir(&data).join("f036.grib2.part").exists());
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(run_dir(&data).join("complete.json")).unwrap())
            .unwrap();
    assert_eq!(manifest["hours"], serde_json::json!([36, 39, 42, 45]));
    assert_eq!(
        filter.requests.load(Ordering::SeqCst),
        5,
        "one broken, four whole"
    );

    // The server, started before the run existed, loads it within a few watch periods.
    let info = support::wait_for(
        Duration::from_secs(30),
        "the fetched forecast in /api/config",
        || config_forecast(&server),
    )
    .await;
    assert_eq!(info.run, "2017-04-24T06:00:00Z");
    assert!(info.source.ends_with("2017042406"), "{}", info.source);
    assert_eq!(
        info.valid_from_ms, 1_493_143_200_000,
        "2017-04-25T18Z, hour +36"
    );
    assert_eq!(
        info.valid_to_ms, 1_493_175_600_000,
        "2017-04-26T03Z, hour +45"
    );

    // A third fetch finds everything in place and downloads nothing.
    let third = fetch_run(&base, &data).await;
    assert!(String::from_utf8_lossy(&third.stdout).contains("(0 downloaded, 4 already here)"));
    assert_eq!(filter.requests.load(Ordering::SeqCst), 5);
}

#[tokio::test(flavor = "multi_thread")]
async fn a_corrupt_file_is_named_and_a_partial_run_is_never_loaded() {
    let (base, _filter) = start_filter(0).await;
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let ok = fetch_run(&base, &data).await;
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );

    // One flipped byte in a stored hour: doctor names the file, the server does not load it.
    let f = run_dir(&data).join("f039.grib2");
    let mut bytes = std::fs::read(&f).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0xff;
    std::fs::write(&f, bytes).unwrap();
    let doctor = Command::new(env!("CARGO_BIN_EXE_homeward"))
        .args(["doctor", "--bind", "127.0.0.1:0", "--data-dir"])
        .arg(&data)
        .output()
        .unwrap();
    let report = String::from_utf8_lossy(&doctor.stdout);
    let line = report
        .lines()
        .find(|l| l.contains("forecast"))
        .unwrap_or_default();
    assert!(line.contains("f039.grib2 is corrupt"), "{report}");
    let tracker = FakeSerial::new();
    let server = Server::start(&data, &["--tracker", &tracker.path]);
    assert_eq!(config_forecast(&server).await, None);
    drop(server);

    // A run still downloading (no manifest) is passed over for the complete one before it.
    std::fs::remove_dir_all(run_dir(&data)).unwrap();
    let again = fetch_run(&base, &data).await;
    assert!(again.status.success());
    let partial = data.join("wind").join("2017042412");
    std::fs::create_dir_all(&partial).unwrap();
    std::fs::write(partial.join("f036.grib2.part"), b"GRIB").unwrap();
    let server = Server::start(&data, &["--tracker", &tracker.path]);
    let info = config_forecast(&server)
        .await
        .expect("the complete run is loaded");
    assert_eq!(info.run, "2017-04-24T06:00:00Z");
}

#[test]
fn offline_is_one_clear_line_and_bad_arguments_are_named() {
    let dir = tempfile::tempdir().unwrap();
    // Nothing listens on port 9 of the loopback.
    let out = fetch("http://127.0.0.1:9", dir.path(), &["--run", "2017042406"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cannot reach http://127.0.0.1:9") && err.contains("offline?"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    let out = fetch("http://127.0.0.1:9", dir.path(), &["--run", "2017042407"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("00, 06, 12 and 18 UTC"));
}
