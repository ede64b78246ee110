//! The server token, asked for once and kept for the browser session (sessionStorage:
//! it survives a reload, not closing the tab).

const KEY: &str = "homeward.token";

fn storage() -> Option<web_sys::Storage> {
    web_sys::window()?.session_storage().ok().flatten()
}

pub fn token() -> Option<String> {
    storage()?
        .get_item(KEY)
        .ok()
        .flatten()
        .filter(|t| !t.is_empty())
}

pub fn set_token(token: Option<&str>) {
    if let Some(s) = storage() {
        let _ = match token {
            Some(t) => s.set_item(KEY, t),
            None => s.remove_item(KEY),
        };
    }
}
