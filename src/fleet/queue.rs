//! The car's outgoing samples between the engine and the Zenoh sender: a bounded queue that
//! drops its oldest sample when full, so the engine never waits for the link.
//!
//! How it fits: the fleet sink ([`super::sink`]) pushes each output's CDR from the engine's
//! thread; the sender ([`super::car`]) pops them on its own thread. The sequence number of a
//! key is taken when a sample enters the queue, so every sample the engine gave counts, the
//! dropped ones too, and a receiver sees the gap.

use std::collections::VecDeque;
use std::sync::{Condvar, Mutex, MutexGuard};
use std::time::Duration;

use crate::fleet::keys::Output;

/// One output sample waiting for the link.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Sample {
    /// Which output (and so which key).
    pub output: Output,
    /// Per key, from 1.
    pub sequence_number: i64,
    /// The message's CDR, encapsulation header included.
    pub payload: Vec<u8>,
}

/// What the queue has seen so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct QueueCounts {
    /// Samples given to the queue.
    pub pushed: u64,
    /// Samples dropped (the oldest, to make room) before the sender took them.
    pub dropped: u64,
    /// Samples waiting now.
    pub len: usize,
}

/// What the sender got from [`SampleQueue::pop`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Popped {
    /// The oldest waiting sample.
    Sample(Sample),
    /// Nothing came within the wait.
    Empty,
    /// The queue was closed and is empty: the sender stops.
    Closed,
}

#[derive(Debug, Default)]
struct State {
    samples: VecDeque<Sample>,
    last_sequence: [i64; Output::ALL.len()],
    counts: QueueCounts,
    closed: bool,
}

/// A bounded multi-producer queue of samples with drop-oldest.
#[derive(Debug)]
pub struct SampleQueue {
    state: Mutex<State>,
    ready: Condvar,
    capacity: usize,
}

fn slot(output: Output) -> usize {
    Output::ALL
        .iter()
        .position(|o| *o == output)
        .unwrap_or_default()
}

impl SampleQueue {
    /// A queue holding at most `capacity` samples (at least one).
    pub fn new(capacity: usize) -> SampleQueue {
        SampleQueue {
            state: Mutex::new(State::default()),
            ready: Condvar::new(),
            capacity: capacity.max(1),
        }
    }

    /// A poisoned lock only means a panic elsewhere; the counts stay meaningful.
    fn lock(&self) -> MutexGuard<'_, State> {
        self.state
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Queues `payload` for `output`; returns its sequence number. Never waits: when the queue
    /// is full the oldest sample goes (counted). After [`close`](Self::close) the sample is
    /// numbered and counted as dropped.
    pub fn push(&self, output: Output, payload: Vec<u8>) -> i64 {
        let mut state = self.lock();
        let sequence = &mut state.last_sequence[slot(output)];
        *sequence += 1;
        let sequence_number = *sequence;
        state.counts.pushed += 1;
        if state.closed {
            state.counts.dropped += 1;
            return sequence_number;
        }
        if state.samples.len() >= self.capacity {
            state.samples.pop_front();
            state.counts.dropped += 1;
        }
        state.samples.push_back(Sample {
            output,
            sequence_number,
            payload,
        });
        state.counts.len = state.samples.len();
        drop(state);
        self.ready.notify_one();
        sequence_number
    }

    /// The oldest sample, waiting at most `wait` for one.
    pub fn pop(&self, wait: Duration) -> Popped {
        let state = self.lock();
        let (mut state, _) = self
            .ready
            .wait_timeout_while(state, wait, |s| s.samples.is_empty() && !s.closed)
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        match state.samples.pop_front() {
            Some(sample) => {
                state.counts.len = state.samples.len();
                Popped::Sample(sample)
            }
            None if state.closed => Popped::Closed,
            None => Popped::Empty,
        }
    }

    /// Refuses new samples; the sender gets what is queued, then [`Popped::Closed`].
    pub fn close(&self) {
        self.lock().closed = true;
        self.ready.notify_all();
    }

    /// Drops what is still queued (counted), for a sender that stops before it sent them.
    pub fn discard(&self) {
        let mut state = self.lock();
        state.counts.dropped += state.samples.len() as u64;
        state.samples.clear();
        state.counts.len = 0;
    }

    /// Counts a sample the sender took but could not send as dropped.
    pub fn note_dropped(&self) {
        self.lock().counts.dropped += 1;
    }

    /// The counts so far.
    pub fn counts(&self) -> QueueCounts {
        self.lock().counts
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(queue: &SampleQueue) -> Sample {
        match queue.pop(Duration::ZERO) {
            Popped::Sample(s) => s,
            other => panic!("expected a sample, got {other:?}"),
        }
    }

    #[test]
    fn a_full_queue_drops_its_oldest_and_counts_it() {
        let queue = SampleQueue::new(3);
        for i in 0..5u8 {
            queue.push(Output::Comfort, vec![i]);
        }
        assert_eq!(
            queue.counts(),
            QueueCounts {
                pushed: 5,
                dropped: 2,
                len: 3
            }
        );
        let kept: Vec<(i64, Vec<u8>)> = (0..3)
            .map(|_| sample(&queue))
            .map(|s| (s.sequence_number, s.payload))
            .collect();
        // The two oldest went; the rest keep their numbers, so the receiver sees 3, 4, 5.
        assert_eq!(kept, [(3, vec![2]), (4, vec![3]), (5, vec![4])]);
        assert_eq!(queue.pop(Duration::from_millis(1)), Popped::Empty);
        assert_eq!(queue.counts().len, 0);
    }

    #[test]
    fn every_key_counts_from_one_on_its_own() {
        let queue = SampleQueue::new(16);
        let order = [
            Output::Comfort,
            Output::Rms,
            Output::Comfort,
            Output::Modes,
            Output::Comfort,
        ];
        let numbers: Vec<i64> = order.iter().map(|o| queue.push(*o, Vec::new())).collect();
        assert_eq!(numbers, [1, 1, 2, 1, 3]);
        let popped: Vec<(Output, i64)> = (0..5)
            .map(|_| sample(&queue))
            .map(|s| (s.output, s.sequence_number))
            .collect();
        assert_eq!(
            popped,
            order.iter().copied().zip(numbers).collect::<Vec<_>>()
        );
    }

    #[test]
    fn closing_lets_the_sender_drain_then_stop() {
        let queue = SampleQueue::new(4);
        queue.push(Output::Rms, vec![1]);
        queue.close();
        assert_eq!(
            queue.push(Output::Rms, vec![2]),
            2,
            "numbered even after close"
        );
        assert_eq!(sample(&queue).payload, [1]);
        assert_eq!(
            queue.pop(Duration::from_secs(5)),
            Popped::Closed,
            "no wait once closed"
        );
        assert_eq!(
            queue.counts(),
            QueueCounts {
                pushed: 2,
                dropped: 1,
                len: 0
            }
        );
    }

    #[test]
    fn a_waiting_sender_wakes_for_a_sample_from_another_thread() {
        let queue = std::sync::Arc::new(SampleQueue::new(4));
        let producer = std::sync::Arc::clone(&queue);
        let thread = std::thread::spawn(move || producer.push(Output::Advice, vec![7]));
        // The wait is a bound, not a timing: the sample arrives long before it.
        let popped = queue.pop(Duration::from_secs(30));
        assert_eq!(thread.join().expect("producer"), 1);
        assert_eq!(
            popped,
            Popped::Sample(Sample {
                output: Output::Advice,
                sequence_number: 1,
                payload: vec![7]
            })
        );
        queue.discard();
        assert_eq!(queue.counts().dropped, 0);
    }
}
