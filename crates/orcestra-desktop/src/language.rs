//! The desktop's side of the language path: checking the gateway URL at start. The request
//! itself (the current view rendered without overlays, the scene with that view's camera,
//! the command) goes out through `orcestra_gateway_client::GatewayJob` on its own thread,
//! shared with the headset; the window polls it and hands the answer to the operator.

/// Refuses a gateway URL the client cannot use (at start, before any window opens).
pub fn check_gateway_url(url: &str) -> Result<(), Box<orcestra_gateway_client::ClientError>> {
    orcestra_gateway_client::GatewayClient::new(url, None)
        .map(|_| ())
        .map_err(Box::new)
}
