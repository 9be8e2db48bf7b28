//! A real `nats-server` with JetStream for the fleet tests, and a TCP proxy in front of
//! it that can cut a host off (a network partition).
#![allow(dead_code, reason = "each test file uses its own part of the helpers")]

use std::net::{TcpListener, TcpStream};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A running `nats-server -js`; killed (and its store removed) when dropped.
pub struct Nats {
    child: Child,
    /// Its client URL.
    pub url: String,
    /// Its port.
    pub port: u16,
    /// Its JetStream store.
    pub dir: PathBuf,
}

impl Drop for Nats {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// A free loopback port.
pub fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn nats_server() -> &'static str {
    let found = Command::new("nats-server")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        found,
        "nats-server is not installed: `cargo xtask test` installs it (the Debian package \
         nats-server), or install it yourself (apt-get install nats-server)"
    );
    "nats-server"
}

impl Nats {
    /// Starts a server with JetStream on a free port; returns when it answers.
    pub fn start(name: &str) -> Nats {
        let dir =
            std::env::temp_dir().join(format!("skillhost-nats-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        Nats::start_at(free_port(), dir)
    }

    /// Starts a server with JetStream on `port`, its store in `dir` (kept from an
    /// earlier server: a restart).
    pub fn start_at(port: u16, dir: PathBuf) -> Nats {
        let mut cmd = Command::new(nats_server());
        cmd.args(["-js", "-a", "127.0.0.1", "-p", &port.to_string(), "-sd"])
            .arg(&dir);
        Nats::spawn(cmd, port, dir)
    }

    /// Starts a server whose configuration includes `auth` (an `authorization`
    /// block, e.g. from `skillhost fleet credentials`), with JetStream.
    pub fn start_with_auth(name: &str, auth: &std::path::Path) -> Nats {
        let dir =
            std::env::temp_dir().join(format!("skillhost-nats-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let port = free_port();
        let conf = auth.with_file_name("nats-server.conf");
        std::fs::write(
            &conf,
            format!(
                "listen: 127.0.0.1:{port}\njetstream {{ store_dir: \"{}\" }}\ninclude ./{}\n",
                dir.display(),
                auth.file_name().unwrap().to_str().unwrap()
            ),
        )
        .unwrap();
        let mut cmd = Command::new(nats_server());
        cmd.arg("-c").arg(&conf);
        Nats::spawn(cmd, port, dir)
    }

    fn spawn(mut cmd: Command, port: u16, dir: PathBuf) -> Nats {
        let child = cmd
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("nats-server starts");
        wait_for_port(port);
        Nats {
            child,
            url: format!("nats://127.0.0.1:{port}"),
            port,
            dir,
        }
    }

    /// Stops the server, keeping its store (for [`Nats::start_at`]).
    pub fn stop(mut self) -> (u16, PathBuf) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let out = (self.port, std::mem::take(&mut self.dir));
        std::mem::forget(self);
        out
    }
}

/// Waits until something listens on loopback `port`.
pub fn wait_for_port(port: u16) {
    let deadline = Instant::now() + Duration::from_secs(20);
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            Instant::now() < deadline,
            "nats-server did not listen on {port}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// A TCP proxy to a NATS server; [`Proxy::cut`] drops every connection through it and
/// refuses new ones until [`Proxy::heal`].
pub struct Proxy {
    /// The URL to connect to instead of the server's.
    pub url: String,
    cut: Arc<AtomicBool>,
}

impl Proxy {
    /// A proxy to `127.0.0.1:target`.
    pub fn to(target: u16) -> Proxy {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let url = format!("nats://{}", listener.local_addr().unwrap());
        let cut = Arc::new(AtomicBool::new(false));
        let flag = cut.clone();
        std::thread::spawn(move || {
            for client in listener.incoming().flatten() {
                if flag.load(Ordering::SeqCst) {
                    continue; // dropped: refused
                }
                let Ok(server) = TcpStream::connect(("127.0.0.1", target)) else {
                    continue;
                };
                for (mut from, mut to) in [
                    (client.try_clone().unwrap(), server.try_clone().unwrap()),
                    (server, client),
                ] {
                    let flag = flag.clone();
                    std::thread::spawn(move || {
                        let _ = from.set_read_timeout(Some(Duration::from_millis(100)));
                        let mut buf = [0u8; 16 << 10];
                        loop {
                            if flag.load(Ordering::SeqCst) {
                                let _ = from.shutdown(std::net::Shutdown::Both);
                                let _ = to.shutdown(std::net::Shutdown::Both);
                                return;
                            }
                            match std::io::Read::read(&mut from, &mut buf) {
                                Ok(0) => {
                                    let _ = to.shutdown(std::net::Shutdown::Both);
                                    return;
                                }
                                Ok(n) => {
                                    if std::io::Write::write_all(&mut to, &buf[..n]).is_err() {
                                        return;
                                    }
                                }
                                Err(e)
                                    if matches!(
                                        e.kind(),
                                        std::io::ErrorKind::WouldBlock
                                            | std::io::ErrorKind::TimedOut
                                    ) => {}
                                Err(_) => {
                                    let _ = to.shutdown(std::net::Shutdown::Both);
                                    return;
                                }
                            }
                        }
                    });
                }
            }
        });
        Proxy { url, cut }
    }

    /// Cuts the link.
    pub fn cut(&self) {
        self.cut.store(true, Ordering::SeqCst);
    }

    /// Restores it.
    pub fn heal(&self) {
        self.cut.store(false, Ordering::SeqCst);
    }
}

/// A cluster of JetStream servers on loopback ports; each node is killed when dropped.
pub struct Cluster {
    /// The nodes, in order (`None` once killed).
    pub nodes: Vec<Option<Child>>,
    /// Every node's client URL, comma-separated (what hosts are given).
    pub urls: String,
    dir: PathBuf,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        for n in self.nodes.iter_mut().flatten() {
            let _ = n.kill();
            let _ = n.wait();
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

impl Cluster {
    /// Starts `n` nodes that route to each other; returns when all listen (JetStream
    /// elects its leader a little later: retry the first bucket creation).
    pub fn start(name: &str, n: usize) -> Cluster {
        let dir =
            std::env::temp_dir().join(format!("skillhost-cluster-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let client: Vec<u16> = (0..n).map(|_| free_port()).collect();
        let route: Vec<u16> = (0..n).map(|_| free_port()).collect();
        let routes: Vec<String> = route
            .iter()
            .map(|p| format!("\"nats-route://127.0.0.1:{p}\""))
            .collect();
        let mut nodes = Vec::new();
        for i in 0..n {
            let conf = dir.join(format!("n{i}.conf"));
            std::fs::write(
                &conf,
                format!(
                    "server_name: n{i}\nlisten: 127.0.0.1:{}\njetstream {{ store_dir: \"{}\" }}\n\
                     cluster {{ name: skillhost, listen: 127.0.0.1:{}, routes: [{}] }}\n",
                    client[i],
                    dir.join(format!("js{i}")).display(),
                    route[i],
                    routes.join(", ")
                ),
            )
            .unwrap();
            let child = Command::new(nats_server())
                .arg("-c")
                .arg(&conf)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("nats-server starts");
            nodes.push(Some(child));
        }
        for p in &client {
            wait_for_port(*p);
        }
        Cluster {
            nodes,
            urls: client
                .iter()
                .map(|p| format!("nats://127.0.0.1:{p}"))
                .collect::<Vec<_>>()
                .join(","),
            dir,
        }
    }

    /// Kills node `i` (SIGKILL).
    pub fn kill(&mut self, i: usize) {
        if let Some(mut n) = self.nodes[i].take() {
            n.kill().unwrap();
            n.wait().unwrap();
        }
    }
}
