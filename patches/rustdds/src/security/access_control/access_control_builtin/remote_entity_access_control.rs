use std::ops::Not;

use crate::{
  discovery::{
    sedp_messages::TopicBuiltinTopicData, DiscoveredReaderData, DiscoveredWriterData,
    PublicationBuiltinTopicData, SubscriptionBuiltinTopicData,
  },
  security::{access_control::*, *},
};
use super::{
  domain_governance_document::TopicRule, domain_participant_permissions_document::Action,
  types::Entity,
};

impl RemoteEntityAccessControl for AccessControlBuiltin {
  fn check_remote_datawriter(
    &self,
    permissions_handle: PermissionsHandle,
    domain_id: u16,
    publication_data: &PublicationBuiltinTopicDataSecure,
  ) -> SecurityResult<bool> {
    let partitions = &[]; // Partitions currently unsupported. TODO: get from publication_data
    let data_tags = &[]; // Data tagging currently unsupported. TODO: get from publication_data

    let PublicationBuiltinTopicDataSecure {
      discovered_writer_data:
        DiscoveredWriterData {
          publication_topic_data: PublicationBuiltinTopicData { topic_name, .. },
          ..
        },
      ..
    } = publication_data;

    // Move the following check to validate_remote_permissions from check_remote_
    // methods, as there we have access to the tokens: "If the PluginClassName
    // or the MajorVersion of the local permissions_token differ from those in
    // the remote_permissions_token, the operation shall return FALSE."

    self.check_entity(
      permissions_handle,
      domain_id,
      topic_name,
      partitions,
      data_tags,
      &Entity::Datawriter,
    )
  }

  // Currently only mocked
  fn check_remote_datareader(
    &self,
    permissions_handle: PermissionsHandle,
    domain_id: u16,
    subscription_data: &SubscriptionBuiltinTopicDataSecure,
  ) -> SecurityResult<(bool, bool)> {
    let partitions = &[]; // Partitions currently unsupported. TODO: get from publication_data
    let data_tags = &[]; // Data tagging currently unsupported. TODO: get from publication_data

    let SubscriptionBuiltinTopicDataSecure {
      discovered_reader_data:
        DiscoveredReaderData {
          subscription_topic_data: SubscriptionBuiltinTopicData { topic_name, .. },
          ..
        },
      ..
    } = subscription_data;

    // This method differs from the other similar ones because of the possibility of
    // a relay only datareader

    let grant = self.get_grant(&permissions_handle)?;
    let domain_rule = self.get_domain_rule(&permissions_handle)?;

    let requested_access_is_unprotected = domain_rule
      .find_topic_rule(topic_name)
      .map(
        |TopicRule {
           enable_read_access_control,
           ..
         }| *enable_read_access_control,
      )
      .is_some_and(bool::not);

    let participant_has_read_access = grant
      .check_action(
        Action::Subscribe,
        domain_id,
        topic_name,
        partitions,
        data_tags,
      )
      .into();

    // Move the following check to validate_remote_permissions from check_remote_
    // methods, as there we have access to the tokens: "If the PluginClassName
    // or the MajorVersion of the local permissions_token differ from those in
    // the remote_permissions_token, the operation shall return FALSE."

    let allow_to_fully_read = requested_access_is_unprotected || participant_has_read_access;

    let relay_only = if allow_to_fully_read {
      // Participant allowed to fully read the topic, relay_only has no meaning
      false
    } else {
      // Participant is not allowed to fully read the topic. But is it allowed to
      // relay it?
      bool::from(grant.check_action(Action::Relay, domain_id, topic_name, partitions, data_tags))
    };

    // check_passed = true means that participant is allowed to either fully read
    // the topic or relay it.
    let check_passed = allow_to_fully_read || relay_only;
    Ok((check_passed, relay_only))
  }

  fn check_remote_topic(
    &self,
    permissions_handle: PermissionsHandle,
    domain_id: u16,
    topic_data: &TopicBuiltinTopicData,
  ) -> SecurityResult<bool> {
    let partitions = &[]; // Partitions currently unsupported. TODO: get from publication_data
    let data_tags = &[]; // Data tagging currently unsupported. TODO: get from publication_data

    let TopicBuiltinTopicData { name, .. } = topic_data;

    // Move the following check to validate_remote_permissions from check_remote_
    // methods, as there we have access to the tokens: "If the PluginClassName
    // or the MajorVersion of the local permissions_token differ from those in
    // the remote_permissions_token, the operation shall return FALSE."

    self.check_entity(
      permissions_handle,
      domain_id,
      name,
      partitions,
      data_tags,
      &Entity::Topic,
    )
  }

  /*
  // Support for this is not yet implemented as the builtin plugin does not need
  // it
  fn check_local_datawriter_match(
    &self,
    _writer_permissions_handle: PermissionsHandle,
    _reader_permissions_handle: PermissionsHandle,
    _publication_data: &PublicationBuiltinTopicDataSecure,
    _subscription_data: &SubscriptionBuiltinTopicDataSecure,
  ) -> SecurityResult<()> {
    // According to 9.4.3 this actually just returns OK, probably reserved for
    // custom plugins
    Ok(())
  }
  */

  /*
  // Support for this is not yet implemented as the builtin plugin does not need
  // it
  fn check_local_datareader_match(
    &self,
    _reader_permissions_handle: PermissionsHandle,
    _writer_permissions_handle: PermissionsHandle,
    _subscription_data: &SubscriptionBuiltinTopicDataSecure,
    _publication_data: &PublicationBuiltinTopicDataSecure,
  ) -> SecurityResult<()> {
    // According to 9.4.3 this actually just returns OK, probably reserved for
    // custom plugins
    Ok(())
  }
  */

  /*
  // Support for this is not yet implemented as the builtin plugin does not need
  // it
  fn check_remote_datawriter_register_instance(
    &self,
    _permissions_handle: PermissionsHandle,
    _reader: DataReader,                   // Needs actual type definition
    _publication_handle: InstanceHandle_t, // Needs actual type definition
    _key: DynamicData,                     // Needs actual type definition
    _instance_handle: InstanceHandle_t,    // Needs actual type definition
  ) -> SecurityResult<()> {
    // According to 9.4.3 this actually just returns OK, probably reserved for
    // custom plugins
    Ok(())
  }
  */

  /*
  // Support for this is not yet implemented as the builtin plugin does not need
  // it
  fn check_remote_datawriter_dispose_instance(
    &self,
    permissions_handle: PermissionsHandle,
    reader: DataReader,                   // Needs actual type definition
    publication_handle: InstanceHandle_t, // Needs actual type definition
    key: DynamicData,                     // Needs actual type definition
  ) -> SecurityResult<()> {
    // According to 9.4.3 this actually just returns OK, probably reserved for
    // custom plugins
    Ok(())
  }
  */
}

#[cfg(test)]
mod tests {
  use std::time::Instant;

  use super::*;
  use crate::{
    security::certificate::DistinguishedName,
    test::test_data::{
      publication_builtin_topic_data, reader_proxy_data, subscription_builtin_topic_data,
      writer_proxy_data,
    },
  };
  use super::super::{
    domain_governance_document::DomainGovernanceDocument,
    domain_participant_permissions_document::DomainParticipantPermissions,
  };

  const DOMAIN: u16 = 52;

  // sros2's default governance: read and write access control on every topic.
  const GOVERNANCE: &str = r#"<dds><domain_access_rules><domain_rule>
    <domains><id>52</id></domains>
    <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
    <enable_join_access_control>true</enable_join_access_control>
    <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
    <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
    <rtps_protection_kind>SIGN</rtps_protection_kind>
    <topic_access_rules><topic_rule>
      <topic_expression>*</topic_expression>
      <enable_discovery_protection>true</enable_discovery_protection>
      <enable_liveliness_protection>true</enable_liveliness_protection>
      <enable_read_access_control>true</enable_read_access_control>
      <enable_write_access_control>true</enable_write_access_control>
      <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
      <data_protection_kind>ENCRYPT</data_protection_kind>
    </topic_rule></topic_access_rules>
  </domain_rule></domain_access_rules></dds>"#;

  // A grant that subscribes to the command topic and publishes only the belief.
  const PERMISSIONS: &str = r#"<dds><permissions><grant name="/wrt/belief_estimator">
    <subject_name>CN=/wrt/belief_estimator</subject_name>
    <validity><not_before>2020-01-01T00:00:00</not_before>
      <not_after>2100-01-01T00:00:00</not_after></validity>
    <allow_rule><domains><id>52</id></domains>
      <publish><topics><topic>rt/wrt/belief</topic></topics></publish>
      <subscribe><topics><topic>rt/wrt/trajectory_command</topic></topics></subscribe>
    </allow_rule>
    <default>DENY</default>
  </grant></permissions></dds>"#;

  // The builtin plugin holding, under handle 1, the permissions of a remote participant (as
  // validate_remote_permissions leaves them) and the local governance's domain rule.
  fn plugin_with_remote_permissions() -> AccessControlBuiltin {
    let mut plugin = AccessControlBuiltin::new();
    let rule = DomainGovernanceDocument::from_xml(GOVERNANCE)
      .unwrap()
      .find_rule(DOMAIN)
      .cloned()
      .unwrap();
    plugin.domain_rules.insert(1, rule);
    plugin.domain_participant_permissions.insert(
      1,
      (
        DistinguishedName::parse("CN=/wrt/belief_estimator").unwrap(),
        DomainParticipantPermissions::from_xml(PERMISSIONS).unwrap(),
      ),
    );
    plugin
  }

  fn writer_on(topic: &str) -> PublicationBuiltinTopicDataSecure {
    let mut publication_topic_data = publication_builtin_topic_data().unwrap();
    publication_topic_data.topic_name = topic.to_string();
    PublicationBuiltinTopicDataSecure::from(DiscoveredWriterData {
      last_updated: Instant::now(),
      writer_proxy: writer_proxy_data().unwrap(),
      publication_topic_data,
      user_data: vec![],
    })
  }

  fn reader_on(topic: &str) -> SubscriptionBuiltinTopicDataSecure {
    let mut subscription_topic_data = subscription_builtin_topic_data().unwrap();
    subscription_topic_data.topic_name = topic.to_string();
    SubscriptionBuiltinTopicDataSecure::from(DiscoveredReaderData {
      reader_proxy: reader_proxy_data().unwrap(),
      subscription_topic_data,
      content_filter: None,
      user_data: vec![],
    })
  }

  #[test]
  fn remote_writer_is_checked_against_the_remote_grant() {
    let plugin = plugin_with_remote_permissions();
    let check = |topic| {
      plugin
        .check_remote_datawriter(1, DOMAIN, &writer_on(topic))
        .unwrap()
    };
    assert!(check("rt/wrt/belief"));
    // subscribing is granted, publishing is not
    assert!(!check("rt/wrt/trajectory_command"));
    assert!(!check("rt/wam/joint_states"));
    // another domain: no rule of the grant applies, the default denies
    assert!(!plugin
      .check_remote_datawriter(1, DOMAIN + 1, &writer_on("rt/wrt/belief"))
      .unwrap());
  }

  #[test]
  fn remote_reader_is_checked_against_the_remote_grant() {
    let plugin = plugin_with_remote_permissions();
    let check = |topic| {
      plugin
        .check_remote_datareader(1, DOMAIN, &reader_on(topic))
        .unwrap()
    };
    assert_eq!(check("rt/wrt/trajectory_command"), (true, false));
    // publishing is granted, subscribing is not (nor relaying)
    assert_eq!(check("rt/wrt/belief"), (false, false));
  }

  #[test]
  fn unknown_remote_permissions_are_an_error_not_a_grant() {
    let plugin = plugin_with_remote_permissions();
    assert!(plugin
      .check_remote_datawriter(2, DOMAIN, &writer_on("rt/wrt/belief"))
      .is_err());
  }
}
