//! CDR round trips of every type, and of random values of the project's own messages.

use proptest::prelude::*;
use wrt_msgs::msg::{Belief, ContactObservation};
use wrt_msgs::{RosType, for_each_type, from_cdr, sample::sample, to_cdr};

fn round_trip<T: RosType>(value: &T) {
    let bytes = to_cdr(value).unwrap();
    assert_eq!(&from_cdr::<T>(&bytes).unwrap(), value, "{}", T::TYPE_NAME);
}

#[test]
fn every_type_round_trips_its_sample_and_default() {
    macro_rules! check {
        ($t:ty) => {{
            round_trip(&sample::<$t>());
            round_trip(&<$t>::default());
            // An empty structure has only rosidl's placeholder, which stays 0 in samples too.
            if !<$t>::DEFINITION.trim().is_empty() {
                assert_ne!(sample::<$t>(), <$t>::default(), "{}", <$t>::TYPE_NAME);
            }
        }};
    }
    for_each_type!(check);
}

#[cfg(feature = "ros2")]
#[test]
fn ros2_client_names_the_types() {
    let t = wrt_msgs::message_type_name::<Belief>();
    assert_eq!(t.dds_msg_type(), "wrt_msgs::msg::dds_::Belief_");
    let s = wrt_msgs::service_type_name::<wrt_msgs::std_srvs::Trigger>();
    assert_eq!((s.package_name(), s.type_name()), ("std_srvs", "Trigger"));
}

prop_compose! {
    fn contact()(
        id in any::<u64>(), outcome in 0u8..4, wp in any::<u32>(),
        names in prop::collection::vec("[a-z0-9_]{0,12}", 0..8),
        q in prop::collection::vec(-10.0f64..10.0, 0..8),
        touched in prop::collection::vec(any::<bool>(), 0..5),
        forces in prop::collection::vec(0.0f64..100.0, 0..5),
        frame in "\\PC{0,16}", sec in any::<i32>(), nanosec in 0u32..1_000_000_000,
    ) -> ContactObservation {
        let mut c = ContactObservation {
            command_id: id, outcome, waypoint_index: wp, joint_names: names,
            joint_positions: q, touched, forces, ..Default::default()
        };
        c.header.frame_id = frame;
        c.header.stamp.sec = sec;
        c.header.stamp.nanosec = nanosec;
        c
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn random_contacts_round_trip(c in contact()) {
        let bytes = to_cdr(&c).unwrap();
        prop_assert_eq!(from_cdr::<ContactObservation>(&bytes).unwrap(), c);
    }

    #[test]
    fn random_beliefs_round_trip(
        cells in prop::collection::vec((any::<u32>(), 0.0f64..1.0), 0..64),
        h in 0.0f64..10.0,
    ) {
        let b = Belief {
            entropy: h,
            cell_indices: cells.iter().map(|c| c.0).collect(),
            probabilities: cells.iter().map(|c| c.1).collect(),
            ..Default::default()
        };
        let bytes = to_cdr(&b).unwrap();
        prop_assert_eq!(from_cdr::<Belief>(&bytes).unwrap(), b);
    }

    #[test]
    fn truncated_bytes_are_errors_not_panics(cut in 0usize..200) {
        let bytes = to_cdr(&sample::<ContactObservation>()).unwrap();
        let cut = cut.min(bytes.len() - 1);
        prop_assert!(from_cdr::<ContactObservation>(&bytes[..cut]).is_err());
    }
}
