//! The operator API's request bodies (JSON, task files, components), through the real
//! router of a host with no skills (`skillhost serve --empty`): the first byte picks an
//! endpoint, the rest is the body. Whatever comes in, the answer is a client error or
//! success — never a panic or a server error.
#![no_main]
use axum::body::Body;
use axum::http::Request;
use std::sync::{Arc, Mutex, OnceLock, RwLock};
use tower::ServiceExt as _;

struct Fixture {
    tokio: tokio::runtime::Runtime,
    router: axum::Router,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let rt = Arc::new(skillhost_runtime::Runtime::new(Default::default()).unwrap());
        let scenario = skillhost_sim::Scenario::shipped("logistics").unwrap();
        let profile = Arc::new(skillhost_sim::Profile::shipped("pr2").unwrap());
        let ctx = skillhost_runtime::Context {
            world: Arc::new(RwLock::new(scenario.world_model(&profile))),
            robot: Arc::new(Mutex::new(skillhost_sim::SimRobot::new(profile, &scenario, 1))),
            cancel: Default::default(),
        };
        let (host, _) =
            skillhost_service::Host::new(rt, ctx, "pr2", "logistics", Default::default())
                .unwrap();
        Fixture {
            // The router times request bodies out (tower-http), so the runtime needs timers.
            tokio: tokio::runtime::Builder::new_current_thread()
                .enable_time()
                .build()
                .unwrap(),
            router: skillhost_service::router(host),
        }
    })
}

const ENDPOINTS: [(&str, &str); 8] = [
    ("POST", "/goals"),
    ("POST", "/tasks"),
    ("POST", "/skills/pick-up/activate"),
    ("PUT", "/skills/pick-up/imports"),
    ("POST", "/skills"),
    ("GET", "/runs/1"),
    ("POST", "/runs/1/resume"),
    ("GET", "/events/log?after=1"),
];

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&pick, body)) = data.split_first() else {
        return;
    };
    let (method, path) = ENDPOINTS[pick as usize % ENDPOINTS.len()];
    let f = fixture();
    let request = Request::builder()
        .method(method)
        .uri(path)
        .header("content-type", "application/json")
        .body(Body::from(body.to_vec()))
        .unwrap();
    let response = f
        .tokio
        .block_on(f.router.clone().oneshot(request))
        .expect("the router answers");
    // A server error means a handler failed on input it should have refused.
    assert!(
        !response.status().is_server_error(),
        "{method} {path}: {}",
        response.status()
    );
});
