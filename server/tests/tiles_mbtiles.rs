//! Offline tiles: an MBTiles file given with `--mbtiles` is served at /tiles/{z}/{x}/{y} in
//! XYZ order (the file stores TMS rows), and the console is told tiles are available.

mod support;

use homeward_wire::ConsoleConfig;
use support::{FakeSerial, Server};

/// The 8-byte PNG signature plus a marker, enough to tell tiles apart.
fn fake_png(tag: u8) -> Vec<u8> {
    vec![0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A, tag]
}

#[tokio::test(flavor = "multi_thread")]
async fn tiles_from_an_mbtiles_file_are_served_in_xyz_order() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("offline.mbtiles");
    let opts = sqlx::sqlite::SqliteConnectOptions::new()
        .filename(&file)
        .create_if_missing(true);
    let db = sqlx::SqlitePool::connect_with(opts).await.unwrap();
    for sql in [
        "CREATE TABLE metadata (name TEXT, value TEXT)",
        "CREATE TABLE tiles (zoom_level INTEGER, tile_column INTEGER, tile_row INTEGER, tile_data BLOB)",
        "INSERT INTO metadata VALUES ('format', 'png')",
    ] {
        sqlx::query(sql).execute(&db).await.unwrap();
    }
    // Zoom 1: TMS row 0 is the southern half, XYZ y = 1.
    for (row, tag) in [(0, 1u8), (1, 2u8)] {
        sqlx::query("INSERT INTO tiles VALUES (1, 1, ?, ?)")
            .bind(row)
            .bind(fake_png(tag))
            .execute(&db)
            .await
            .unwrap();
    }
    db.close().await;

    let tracker = FakeSerial::new();
    let server = Server::start(
        dir.path(),
        &[
            "--tracker",
            &tracker.path,
            "--mbtiles",
            file.to_str().unwrap(),
        ],
    );
    let config: ConsoleConfig = reqwest::get(server.url("/api/config"))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert!(config.offline_tiles);

    let south = reqwest::get(server.url("/tiles/1/1/1.png")).await.unwrap();
    assert_eq!(south.status(), 200);
    assert_eq!(south.headers()["content-type"], "image/png");
    assert_eq!(south.bytes().await.unwrap().to_vec(), fake_png(1));
    let north = reqwest::get(server.url("/tiles/1/1/0"))
        .await
        .unwrap()
        .bytes()
        .await
        .unwrap();
    assert_eq!(north.to_vec(), fake_png(2));
    assert_eq!(
        reqwest::get(server.url("/tiles/1/0/0.png"))
            .await
            .unwrap()
            .status(),
        404
    );
    assert_eq!(
        reqwest::get(server.url("/tiles/1/9/0.png"))
            .await
            .unwrap()
            .status(),
        404
    );
    assert_eq!(
        reqwest::get(server.url("/tiles/1/1/x.png"))
            .await
            .unwrap()
            .status(),
        400
    );
}
