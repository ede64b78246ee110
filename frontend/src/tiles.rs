//! Which tiles the map gets: the server's tile URL template, the MBTiles file it serves at
//! `/tiles`, or none. The offline vector base map (`basemap.rs`) is always drawn, and a
//! tile that fails to load is replaced by a transparent pixel, so the map never shows a
//! broken image.

use homeward_wire::ConsoleConfig;

/// URL template of the server's MBTiles endpoint.
pub const OFFLINE_TEMPLATE: &str = "/tiles/{z}/{x}/{y}";

/// A transparent 1×1 GIF: what a tile that fails to load shows instead (the base map
/// stays visible).
pub const TRANSPARENT_PIXEL: &str =
    "data:image/gif;base64,R0lGODlhAQABAIAAAAAAAP///yH5BAEAAAAALAAAAAABAAEAAAIBRAA7";

/// The tile source chosen from the server's configuration.
#[derive(Debug, Clone, PartialEq)]
pub enum TileSource {
    /// A tile URL template and its attribution.
    Remote {
        template: String,
        attribution: String,
    },
    /// The server's MBTiles file.
    Offline,
    /// No tiles: the base map alone.
    BaseMap,
}

impl TileSource {
    /// A configured template wins over offline tiles; an empty template counts as none.
    pub fn from_config(config: &ConsoleConfig) -> Self {
        match config.tile_url.as_deref().map(str::trim) {
            Some(t) if !t.is_empty() => TileSource::Remote {
                template: t.to_string(),
                attribution: config.tile_attribution.clone().unwrap_or_default(),
            },
            _ if config.offline_tiles => TileSource::Offline,
            _ => TileSource::BaseMap,
        }
    }

    pub fn label(&self) -> &'static str {
        match self {
            TileSource::Remote { .. } => "tiles",
            TileSource::Offline => "offline tiles",
            TileSource::BaseMap => "base map",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_configured_template_is_used_with_its_attribution() {
        let c = ConsoleConfig {
            tile_url: Some("https://t.example/{z}/{x}/{y}.png".into()),
            offline_tiles: true,
            tile_attribution: Some("© example".into()),
            ..Default::default()
        };
        assert_eq!(
            TileSource::from_config(&c),
            TileSource::Remote {
                template: "https://t.example/{z}/{x}/{y}.png".into(),
                attribution: "© example".into()
            }
        );
    }

    #[test]
    fn without_a_template_the_servers_mbtiles_are_used() {
        let c = ConsoleConfig {
            tile_url: Some("  ".into()),
            offline_tiles: true,
            tile_attribution: None,
            ..Default::default()
        };
        assert_eq!(TileSource::from_config(&c), TileSource::Offline);
    }

    #[test]
    fn with_neither_the_map_shows_the_base_map_alone() {
        assert_eq!(
            TileSource::from_config(&ConsoleConfig::default()),
            TileSource::BaseMap
        );
    }
}
