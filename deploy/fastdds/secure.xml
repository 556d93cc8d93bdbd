<?xml version="1.0" encoding="UTF-8"?>
<!--
  DDS Security for one identity (here: camera), with the material that
  deploy/security/make-pki.sh writes, installed under /etc/nextview/security:
  PKI-DH authentication against the identity CA, access control by the signed governance and
  this identity's signed permissions, AES-GCM encryption of discovery, liveliness, RTPS
  messages and data (as the governance says).

  nextview's own components need no file for this: `--set dds.security_dir=/etc/nextview/security`
  sets the same properties, with the identity named after the component (dds.security_identity
  to choose another), and checks every file with OpenSSL first so that a bad one is named.
  This file is for other Fast DDS programs that must talk to a secured nextview (copy it per
  identity and change "camera"):
    FASTRTPS_DEFAULT_PROFILES_FILE=secure.xml your_program
  or `--set dds.profiles_file=deploy/fastdds/secure.xml --set dds.participant_profile=nextview_secure`.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="nextview_secure" is_default_profile="true">
      <rtps>
        <name>nextview</name>
        <propertiesPolicy>
          <properties>
            <property><name>dds.sec.auth.plugin</name><value>builtin.PKI-DH</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.identity_ca</name>
              <value>file:///etc/nextview/security/ca/identity_ca.cert.pem</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.identity_certificate</name>
              <value>file:///etc/nextview/security/identities/camera/cert.pem</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.private_key</name>
              <value>file:///etc/nextview/security/identities/camera/key.pem</value></property>
            <property><name>dds.sec.access.plugin</name><value>builtin.Access-Permissions</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.permissions_ca</name>
              <value>file:///etc/nextview/security/ca/permissions_ca.cert.pem</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.governance</name>
              <value>file:///etc/nextview/security/governance.p7s</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.permissions</name>
              <value>file:///etc/nextview/security/identities/camera/permissions.p7s</value></property>
            <property><name>dds.sec.crypto.plugin</name><value>builtin.AES-GCM-GMAC</value></property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>

    <data_writer profile_name="nextview_writer">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="nextview_reader">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
