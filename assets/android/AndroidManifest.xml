<?xml version="1.0" encoding="utf-8"?>
<!--
  Template of the Quest APK's manifest (`cargo xtask apk`; checked by `cargo xtask manifest-check`,
  part of `cargo xtask test`). xtask fills in the VERSION_NAME and VERSION_CODE placeholders
  (between at signs) from the workspace version before aapt2 compiles it. Based on the verified
  reference manifest ../shared/android/AndroidManifest.xml; the native library is
  lib/arm64-v8a/liborcestra_xr.so (android.app.lib_name "orcestra_xr").
  Debian's aapt2 (Android 10) does not know <queries> (API 30); xtask links with
  warn-manifest-validation, so it warns and still compiles the element in.
-->
<manifest xmlns:android="http://schemas.android.com/apk/res/android"
    package="org.orcestra.twin"
    android:versionCode="@VERSION_CODE@"
    android:versionName="@VERSION_NAME@"
    android:installLocation="auto">

    <uses-sdk android:minSdkVersion="29" android:targetSdkVersion="32" />

    <uses-feature android:name="android.hardware.vr.headtracking" android:version="1" android:required="true" />
    <uses-feature android:name="com.oculus.feature.PASSTHROUGH" android:required="false" />
    <uses-feature android:name="oculus.software.handtracking" android:required="false" />
    <uses-feature android:name="android.hardware.vulkan.version" android:version="0x401000" android:required="true" />

    <uses-permission android:name="android.permission.INTERNET" />
    <uses-permission android:name="android.permission.RECORD_AUDIO" />
    <uses-permission android:name="com.oculus.permission.HAND_TRACKING" />
    <uses-permission android:name="com.oculus.permission.USE_SCENE" />
    <uses-permission android:name="com.oculus.permission.USE_ANCHOR_API" />
    <uses-permission android:name="org.khronos.openxr.permission.OPENXR" />
    <uses-permission android:name="org.khronos.openxr.permission.OPENXR_SYSTEM" />

    <!-- Android 11+ package visibility: lets the Khronos loader find the runtime broker -->
    <queries>
        <provider android:authorities="org.khronos.openxr.runtime_broker;org.khronos.openxr.system_runtime_broker" />
        <intent>
            <action android:name="org.khronos.openxr.OpenXRRuntimeService" />
        </intent>
        <intent>
            <action android:name="org.khronos.openxr.OpenXRApiLayerService" />
        </intent>
    </queries>

    <application
        android:label="orcestra"
        android:hasCode="false"
        android:extractNativeLibs="true"
        android:allowBackup="false">

        <meta-data android:name="com.oculus.supportedDevices" android:value="quest3|quest3s|quest2|questpro" />
        <meta-data android:name="com.oculus.vr.focusaware" android:value="true" />

        <activity
            android:name="android.app.NativeActivity"
            android:label="orcestra"
            android:exported="true"
            android:launchMode="singleTask"
            android:screenOrientation="landscape"
            android:resizeableActivity="false"
            android:excludeFromRecents="false"
            android:theme="@android:style/Theme.Black.NoTitleBar.Fullscreen"
            android:configChanges="density|keyboard|keyboardHidden|navigation|orientation|screenLayout|screenSize|uiMode">
            <meta-data android:name="android.app.lib_name" android:value="orcestra_xr" />
            <intent-filter>
                <action android:name="android.intent.action.MAIN" />
                <category android:name="android.intent.category.LAUNCHER" />
                <category android:name="com.oculus.intent.category.VR" />
                <category android:name="org.khronos.openxr.intent.category.IMMERSIVE_HMD" />
            </intent-filter>
        </activity>
    </application>
</manifest>
