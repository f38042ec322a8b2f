//! The DDS side: a ROS 2 node on `ros2-client` over RustDDS ([`RosNode`]), typed
//! publishers and subscriptions with the QoS of `node.toml`, and a wait on several
//! subscriptions at once ([`Waiter`], mio readiness with a timeout).
//!
//! Loopback only (`loopback_only = true`): the participant is built with RustDDS's
//! `with_only_networks([127.0.0.1])`, so it joins multicast, sends multicast and
//! advertises unicast locators on the loopback interface only, and `same_host_loopback`,
//! which announces discovery to the localhost peers `127.0.0.1:<SPDP ports>` so that two
//! participants on one host find each other without multicast. RustDDS still binds its
//! unicast sockets to `0.0.0.0` (documented there as not a transport-level ACL), but it
//! sends to no other address.

use crate::config::{Delivery, NodeConfig};
use crate::msgs::RosType;
use ros2_client::qos::{History, Reliability, WhenFull};
use ros2_client::{
    Context, Name, Node, NodeName, NodeOptions, Publisher, QosProfile, Subscription,
};
use rustdds::mio1::{Events, Interest, Poll, Token};
use std::net::{IpAddr, Ipv4Addr};
use std::time::{Duration, Instant};

/// A DDS or ROS setup failure.
#[derive(Debug, thiserror::Error)]
pub enum TransportError {
    /// The participant, node or an endpoint could not be created.
    #[error("creating the {what}: {message}")]
    Create {
        /// What.
        what: String,
        /// The library's message.
        message: String,
    },
    /// A publication failed.
    #[error("publishing on {topic}: {message}")]
    Publish {
        /// The topic.
        topic: String,
        /// The library's message.
        message: String,
    },
    /// No peer matched in time.
    #[error(
        "no {what} matched on {topic} within {secs} s (is the other process running on the same ROS domain?)"
    )]
    NoPeer {
        /// Subscriber or publisher.
        what: &'static str,
        /// The topic.
        topic: String,
        /// The wait, seconds.
        secs: u64,
    },
}

fn create(what: impl Into<String>, e: impl std::fmt::Debug) -> TransportError {
    TransportError::Create {
        what: what.into(),
        message: format!("{e:?}"),
    }
}

/// The ROS QoS profile of a delivery kind with keep-last `depth`.
pub fn qos_profile(delivery: Delivery, depth: usize) -> QosProfile {
    let base = QosProfile::publisher_default().history(History::KeepLast { depth });
    match delivery {
        Delivery::BestEffort => base.reliability(Reliability::BestEffort),
        Delivery::Reliable => base.reliability(Reliability::Reliable {
            when_full: WhenFull::Wait(Duration::from_millis(500)),
        }),
    }
}

/// A ROS 2 node with its spinner running (graph and match bookkeeping) on a thread.
pub struct RosNode {
    node: Node,
}

impl RosNode {
    /// The node of `config`, named `name` (in `config.namespace`).
    pub fn new(config: &NodeConfig, name: &str) -> Result<Self, TransportError> {
        let mut b = rustdds::DomainParticipantBuilder::new(config.domain_id);
        if config.loopback_only {
            b = b
                .with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)])
                .same_host_loopback(true);
        }
        let dp = b.build().map_err(|e| create("DDS participant", e))?;
        let ctx = Context::from_domain_participant(dp).map_err(|e| create("ROS context", e))?;
        let node_name =
            NodeName::new(&config.namespace, name).map_err(|e| create("node name", e))?;
        let mut node = ctx
            .new_node(node_name, NodeOptions::new().enable_rosout(false))
            .map_err(|e| create("node", e))?;
        let spinner = node.spinner().map_err(|e| create("spinner", e))?;
        std::thread::spawn(move || futures::executor::block_on(spinner.spin()));
        Ok(Self { node })
    }

    /// A publisher of `T` on `topic`.
    pub fn publisher<T: RosType>(
        &mut self,
        topic: &str,
        qos: &QosProfile,
    ) -> Result<Pub<T>, TransportError> {
        let name = Name::parse(topic).map_err(|e| create(format!("topic name {topic}"), e))?;
        let t = self
            .node
            .create_topic(&name, T::type_name(), qos)
            .map_err(|e| create(format!("topic {topic}"), e))?;
        let p = self
            .node
            .create_publisher::<T>(&t, Some(qos.clone()))
            .map_err(|e| create(format!("publisher on {topic}"), e))?;
        Ok(Pub {
            inner: p,
            topic: topic.to_string(),
        })
    }

    /// A subscription to `T` on `topic`.
    pub fn subscription<T: RosType>(
        &mut self,
        topic: &str,
        qos: &QosProfile,
    ) -> Result<Sub<T>, TransportError> {
        let name = Name::parse(topic).map_err(|e| create(format!("topic name {topic}"), e))?;
        let t = self
            .node
            .create_topic(&name, T::type_name(), qos)
            .map_err(|e| create(format!("topic {topic}"), e))?;
        let s = self
            .node
            .create_subscription::<T>(&t, Some(qos.clone()))
            .map_err(|e| create(format!("subscription to {topic}"), e))?;
        Ok(Sub {
            inner: s,
            topic: topic.to_string(),
        })
    }

    /// Waits until `p` has a matched subscriber, at most `timeout`.
    pub fn wait_subscriber<T: RosType>(
        &self,
        p: &Pub<T>,
        timeout: Duration,
    ) -> Result<(), TransportError> {
        let end = Instant::now() + timeout;
        while p.inner.get_subscription_count(&self.node) == 0 {
            if Instant::now() > end {
                return Err(TransportError::NoPeer {
                    what: "subscriber",
                    topic: p.topic.clone(),
                    secs: timeout.as_secs(),
                });
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        Ok(())
    }

    /// Waits until `s` has a matched publisher, at most `timeout`.
    pub fn wait_publisher<T: RosType>(
        &self,
        s: &Sub<T>,
        timeout: Duration,
    ) -> Result<(), TransportError> {
        let end = Instant::now() + timeout;
        while s.inner.get_publisher_count(&self.node) == 0 {
            if Instant::now() > end {
                return Err(TransportError::NoPeer {
                    what: "publisher",
                    topic: s.topic.clone(),
                    secs: timeout.as_secs(),
                });
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        Ok(())
    }
}

/// A typed publisher that remembers its topic.
pub struct Pub<T: RosType> {
    inner: Publisher<T>,
    topic: String,
}

impl<T: RosType> Pub<T> {
    /// Publishes `msg`.
    pub fn publish(&self, msg: T) -> Result<(), TransportError> {
        self.inner
            .publish(msg)
            .map_err(|e| TransportError::Publish {
                topic: self.topic.clone(),
                message: format!("{e:?}"),
            })
    }

    /// The topic.
    pub fn topic(&self) -> &str {
        &self.topic
    }
}

/// A typed subscription that remembers its topic.
pub struct Sub<T: RosType> {
    inner: Subscription<T>,
    topic: String,
}

impl<T: RosType> Sub<T> {
    /// The next sample: `Ok(None)` when none is waiting, `Err` (with the reason) for a
    /// sample that does not decode as `T` (a message of the wrong size or type), which is
    /// consumed.
    pub fn take(&self) -> Result<Option<T>, String> {
        match self.inner.take() {
            Ok(Some((m, _))) => Ok(Some(m)),
            Ok(None) => Ok(None),
            Err(e) => Err(format!("{e:?}")),
        }
    }

    /// The topic.
    pub fn topic(&self) -> &str {
        &self.topic
    }
}

/// Waits for any of several subscriptions to have data.
pub struct Waiter {
    poll: Poll,
    events: Events,
    next: usize,
}

impl Waiter {
    /// A waiter with nothing registered.
    pub fn new() -> Result<Self, TransportError> {
        Ok(Self {
            poll: Poll::new().map_err(|e| create("poll", e))?,
            events: Events::with_capacity(64),
            next: 0,
        })
    }

    /// Wakes on samples of `s`.
    pub fn register<T: RosType>(&mut self, s: &mut Sub<T>) -> Result<(), TransportError> {
        self.next += 1;
        self.poll
            .registry()
            .register(&mut s.inner, Token(self.next), Interest::READABLE)
            .map_err(|e| create(format!("poll registration of {}", s.topic), e))
    }

    /// Blocks until some registered subscription may have data, at most `timeout`.
    /// Readiness is edge-triggered: drain every subscription after it returns.
    pub fn wait(&mut self, timeout: Duration) {
        let _ = self.poll.poll(&mut self.events, Some(timeout));
    }
}
