// SPDX-License-Identifier: MIT
// Flinch.cs: the Flinch C ABI (plugin/include/flinch/flinch.h) for C#, as Unity uses it: drop this
// file into Assets/Plugins with libflinch.so / flinch.dll / libflinch.dylib beside it.
//
// It is a mirror of flinch.h and nothing more: every FLINCH_API function is one [DllImport] in
// Native (Native.WorldStep is flinch_world_step), every struct a blittable sequential struct with
// the C fields in the C order (snake_case becomes camelCase), every enum a 4-byte int enum with the
// C values. flinch.h holds the contract (limits, units, ownership, how long a string lives); the
// comments here only say how a C type is passed. tests/csharp checks, under Mono, that every size,
// offset and value equals the C compiler's and that the binding names exactly the header's
// functions.
//
// - const char* results (and out-params) are IntPtr: read them with Native.PtrToStringUtf8 while
//   flinch.h says they are valid.
// - Callbacks (log, alloc, free) are IntPtr fields of ContextDef: set them with
//   Marshal.GetFunctionPointerForDelegate of a LogFn / AllocFn / FreeFn that you keep alive (a
//   static field) as long as the context. Under IL2CPP the target must be a static method marked
//   [AOT.MonoPInvokeCallback(typeof(LogFn))].
// - Arrays the def points at (joint names, parents, bind pose, role map) are IntPtr: pin them
//   (GCHandle.Alloc(array, GCHandleType.Pinned)) or use Utf8StringArray for the names, for the
//   duration of Native.CharacterCreate.
// - float[3] and float[4] are Vec3 and Quat (the layout of UnityEngine.Vector3 and Quaternion).
// - Transform and Event share their names with UnityEngine's: in a script that uses both
//   namespaces, write Flinch.Transform and Flinch.Event (or a using alias).
using System;
using System.Runtime.InteropServices;
using System.Text;

namespace Flinch
{
    // ---- enums (flinch.h: a C enum is 4 bytes) ----------------------------------------------------

    /// <summary>flinch_result: what a call returns.</summary>
    public enum Result : int
    {
        Ok = 0,
        ErrorInvalidArgument = 1,
        ErrorNullPointer = 2,
        ErrorInvalidHandle = 3,
        ErrorWrongVersion = 4,
        ErrorCorruptData = 5,
        ErrorBufferTooSmall = 6,
        ErrorOutOfMemory = 7,
        ErrorNotFound = 8,
        ErrorUninitializedDef = 9,
        ErrorInternal = 10
    }

    /// <summary>flinch_axes: a host's axes and units.</summary>
    public enum Axes : int
    {
        Flinch = 0,
        Unity = 1,
        Unreal = 2
    }

    /// <summary>flinch_role: the canonical humanoid's roles, in role-map order.</summary>
    public enum Role : int
    {
        Pelvis = 0,
        Spine = 1,
        Chest = 2,
        Neck = 3,
        Head = 4,
        ClavicleL = 5,
        UpperArmL = 6,
        ForearmL = 7,
        HandL = 8,
        ClavicleR = 9,
        UpperArmR = 10,
        ForearmR = 11,
        HandR = 12,
        ThighL = 13,
        ShinL = 14,
        FootL = 15,
        ToeL = 16,
        ThighR = 17,
        ShinR = 18,
        FootR = 19,
        ToeR = 20
    }

    /// <summary>flinch_log_level: severity of a log message.</summary>
    public enum LogLevel : int
    {
        Debug = 0,
        Info = 1,
        Warning = 2,
        Error = 3
    }

    /// <summary>flinch_event_type: what happened (Event.type).</summary>
    public enum EventType : int
    {
        None = 0,
        AnticipationStarted = 1,
        Contact = 2,
        Recovered = 3,
        HostHit = 4,
        ThreatRecognised = 5,
        ThreatKindUnknown = 6,
        KnockedDown = 7,
        Reaction = 8
    }

    /// <summary>flinch_character_state: what a character is doing.</summary>
    public enum CharacterState : int
    {
        Idle = 0,
        Anticipating = 1,
        Responding = 2,
        Recovering = 3,
        KnockedDown = 4
    }

    /// <summary>flinch_pose_space: the frame of Native.CharacterGetPose's transforms.</summary>
    public enum PoseSpace : int
    {
        Local = 0,
        Model = 1
    }

    /// <summary>flinch_animation_source: what an unthreatened character shows.</summary>
    public enum AnimationSource : int
    {
        FlinchIdle = 0,
        HostPose = 1
    }

    /// <summary>flinch_threat_contact: who decides that a host-flown threat touched a body.</summary>
    public enum ThreatContact : int
    {
        ByFlinch = 0,
        ByHost = 1
    }

    // ---- vectors (float[3], float[4]) ---------------------------------------------------------------

    /// <summary>A C float[3]: x, y, z in the world's axes and units.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Vec3
    {
        public float x;
        public float y;
        public float z;

        public Vec3(float x, float y, float z)
        {
            this.x = x;
            this.y = y;
            this.z = z;
        }
    }

    /// <summary>A C float[4] quaternion: x, y, z, w.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Quat
    {
        public float x;
        public float y;
        public float z;
        public float w;

        public Quat(float x, float y, float z, float w)
        {
            this.x = x;
            this.y = y;
            this.z = z;
            this.w = w;
        }
    }

    // ---- handles (copy freely; all-zero is the null handle) ---------------------------------------

    /// <summary>flinch_context.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Context
    {
        public uint index;
        public uint generation;
        public bool IsNull { get { return generation == 0; } }
    }

    /// <summary>flinch_library.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Library
    {
        public uint index;
        public uint generation;
        public bool IsNull { get { return generation == 0; } }
    }

    /// <summary>flinch_classifier.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Classifier
    {
        public uint index;
        public uint generation;
        public bool IsNull { get { return generation == 0; } }
    }

    /// <summary>flinch_world.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct World
    {
        public uint index;
        public uint generation;
        public uint contextGeneration;
        public bool IsNull { get { return generation == 0; } }
    }

    /// <summary>flinch_character.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Character
    {
        public uint index;
        public uint generation;
        public bool IsNull { get { return generation == 0; } }
    }

    /// <summary>flinch_threat.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Threat
    {
        public uint index;
        public uint generation;
        public bool IsNull { get { return generation == 0; } }
    }

    // ---- structs ----------------------------------------------------------------------------------

    /// <summary>flinch_transform: rotate, then translate.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Transform
    {
        public Vec3 translation;
        public Quat rotation;
    }

    /// <summary>flinch_context_def. Start from Native.DefaultContextDef().</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ContextDef
    {
        public uint apiVersion;
        /// <summary>flinch_log_fn: Marshal.GetFunctionPointerForDelegate of a LogFn, or zero.</summary>
        public IntPtr log;
        public LogLevel logLevel;
        /// <summary>flinch_alloc_fn: of an AllocFn, or zero (set with free).</summary>
        public IntPtr alloc;
        /// <summary>flinch_free_fn: of a FreeFn, or zero (set with alloc).</summary>
        public IntPtr free;
        public IntPtr userData;
        /// <summary>Set by Native.DefaultContextDef. Do not set.</summary>
        public int internalValue;
    }

    /// <summary>flinch_world_def. Start from Native.DefaultWorldDef().</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct WorldDef
    {
        public Axes axes;
        public float physicsStep;
        /// <summary>CPU per step for checking choices, in us (0: off; default 1000).</summary>
        public float verifyBudgetUs;
        /// <summary>Set by Native.DefaultWorldDef. Do not set.</summary>
        public int internalValue;
    }

    /// <summary>flinch_event: one event of a world (Native.WorldPollEvent).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Event
    {
        public EventType type;
        public Character character;
        public Threat threat;
        public float time;
        public int clipIndex;
        /// <summary>const char*, owned by the world until the next poll: GetClipName() copies it.</summary>
        public IntPtr clipName;
        public int segmentIndex;
        /// <summary>const char*, valid like clipName: GetSegmentName() copies it.</summary>
        public IntPtr segmentName;
        public Vec3 point;
        public Vec3 impulse;
        public float damage;

        public string GetClipName() { return Native.PtrToStringUtf8(clipName); }
        public string GetSegmentName() { return Native.PtrToStringUtf8(segmentName); }
    }

    /// <summary>flinch_character_def. Start from Native.DefaultCharacterDef().</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct CharacterDef
    {
        public Library library;
        public Classifier classifier;
        public uint jointCount;
        /// <summary>const char* const*: jointCount NUL-terminated UTF-8 names (Utf8StringArray).</summary>
        public IntPtr jointNames;
        /// <summary>const int32_t*: jointCount parent indices (a pinned int[]).</summary>
        public IntPtr jointParents;
        /// <summary>const flinch_transform*: jointCount bind transforms (a pinned Transform[]).</summary>
        public IntPtr bindPose;
        /// <summary>const int32_t*: zero, or Constants.RoleCount joint indices (a pinned int[]).</summary>
        public IntPtr roleMap;
        public Vec3 position;
        public float yaw;
        public float idlePhase;
        public float recognitionHorizon;
        public float reactionDelay;
        public float selectionNoise;
        public float failureRate;
        public ulong seed;
        public int anticipate;
        /// <summary>Set by Native.DefaultCharacterDef. Do not set.</summary>
        public int internalValue;
    }

    /// <summary>flinch_threat_def. Start from Native.DefaultThreatDef().</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ThreatDef
    {
        public Vec3 position;
        public Vec3 velocity;
        public float mass;
        public float radius;
        public float restitution;
        /// <summary>Set by Native.DefaultThreatDef. Do not set.</summary>
        public int internalValue;
    }

    /// <summary>flinch_threat_state: a ball's state (Native.ThreatGetState).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ThreatState
    {
        public Vec3 position;
        public Vec3 velocity;
        public int inFlight;
    }

    // ---- callbacks --------------------------------------------------------------------------------

    /// <summary>flinch_log_fn. message: NUL-terminated UTF-8, valid during the call only.</summary>
    [UnmanagedFunctionPointer(CallingConvention.Cdecl)]
    public delegate void LogFn(IntPtr userData, LogLevel level, IntPtr message);

    /// <summary>flinch_alloc_fn: size bytes aligned to alignment, or zero when out of memory.</summary>
    [UnmanagedFunctionPointer(CallingConvention.Cdecl)]
    public delegate IntPtr AllocFn(IntPtr userData, UIntPtr size, UIntPtr alignment);

    /// <summary>flinch_free_fn: frees what the matching AllocFn returned.</summary>
    [UnmanagedFunctionPointer(CallingConvention.Cdecl)]
    public delegate void FreeFn(IntPtr userData, IntPtr ptr, UIntPtr size, UIntPtr alignment);

    // ---- constants --------------------------------------------------------------------------------

    /// <summary>The #define constants of flinch.h.</summary>
    public static class Constants
    {
        public const uint ApiVersionMajor = 0;
        public const uint ApiVersionMinor = 7;
        /// <summary>FLINCH_API_VERSION: (major &lt;&lt; 16) | minor, for ContextDef.apiVersion.</summary>
        public const uint ApiVersion = (ApiVersionMajor << 16) | ApiVersionMinor;
        /// <summary>FLINCH_ROLE_COUNT: the length of a role map.</summary>
        public const uint RoleCount = 21;
    }

    // ---- functions --------------------------------------------------------------------------------

    /// <summary>Every FLINCH_API function of flinch.h, in its order.</summary>
    public static class Native
    {
#if (UNITY_IOS || UNITY_WEBGL) && !UNITY_EDITOR
        public const string LibraryName = "__Internal";  // linked statically into the player
#else
        public const string LibraryName = "flinch";  // libflinch.so, flinch.dll, libflinch.dylib
#endif

        /// <summary>A NUL-terminated UTF-8 string from Flinch as a string ("" for zero).</summary>
        public static string PtrToStringUtf8(IntPtr text)
        {
            if (text == IntPtr.Zero) return "";
            int length = 0;
            while (Marshal.ReadByte(text, length) != 0) ++length;
            var bytes = new byte[length];
            Marshal.Copy(text, bytes, 0, length);
            return Encoding.UTF8.GetString(bytes);
        }

        // Versions

        [DllImport(LibraryName, EntryPoint = "flinch_get_version", CallingConvention = CallingConvention.Cdecl)]
        public static extern uint GetVersion();

        /// <summary>A static string: PtrToStringUtf8.</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_get_version_string", CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr GetVersionString();

        // Results

        /// <summary>A static string: PtrToStringUtf8.</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_result_string", CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr ResultString(Result result);

        // Context

        [DllImport(LibraryName, EntryPoint = "flinch_default_context_def", CallingConvention = CallingConvention.Cdecl)]
        public static extern ContextDef DefaultContextDef();

        [DllImport(LibraryName, EntryPoint = "flinch_context_create", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ContextCreate(ref ContextDef def, out Context outContext);

        /// <summary>Valid until the next ContextCreate on this thread: PtrToStringUtf8.</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_last_create_error", CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr LastCreateError();

        [DllImport(LibraryName, EntryPoint = "flinch_context_destroy", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ContextDestroy(Context ctx);

        /// <summary>Valid until the next call on ctx: PtrToStringUtf8.</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_context_last_error", CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr ContextLastError(Context ctx);

        // Clip library

        [DllImport(LibraryName, EntryPoint = "flinch_library_load", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result LibraryLoad(Context ctx, byte[] bytes, UIntPtr size, out Library outLibrary);

        /// <summary>bytes: native memory (Marshal.AllocHGlobal, NativeArray's GetUnsafeReadOnlyPtr).</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_library_load", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result LibraryLoad(Context ctx, IntPtr bytes, UIntPtr size, out Library outLibrary);

        [DllImport(LibraryName, EntryPoint = "flinch_library_destroy", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result LibraryDestroy(Context ctx, Library lib);

        [DllImport(LibraryName, EntryPoint = "flinch_library_clip_count", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result LibraryClipCount(Context ctx, Library lib, out uint outCount);

        /// <summary>buffer: null with bufferSize 0 to query outLength (bytes, without the NUL).</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_library_clip_name", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result LibraryClipName(Context ctx, Library lib, uint clipIndex,
            [Out] byte[] buffer, UIntPtr bufferSize, out UIntPtr outLength);

        [DllImport(LibraryName, EntryPoint = "flinch_library_clip_duration", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result LibraryClipDuration(Context ctx, Library lib, uint clipIndex, out float outSeconds);

        [DllImport(LibraryName, EntryPoint = "flinch_library_joint_count", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result LibraryJointCount(Context ctx, Library lib, out uint outCount);

        /// <summary>As LibraryClipName.</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_library_joint_name", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result LibraryJointName(Context ctx, Library lib, uint jointIndex,
            [Out] byte[] buffer, UIntPtr bufferSize, out UIntPtr outLength);

        /// <summary>outParents, outBindPose: null with jointCapacity 0 to query outJointCount.</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_library_skeleton", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result LibrarySkeleton(Context ctx, Library lib, Axes axes, [Out] int[] outParents,
            [Out] Transform[] outBindPose, uint jointCapacity, out uint outJointCount);

        // Classifier

        [DllImport(LibraryName, EntryPoint = "flinch_classifier_load", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ClassifierLoad(Context ctx, byte[] bytes, UIntPtr size, out Classifier outClassifier);

        /// <summary>bytes: native memory, as LibraryLoad's.</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_classifier_load", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ClassifierLoad(Context ctx, IntPtr bytes, UIntPtr size, out Classifier outClassifier);

        [DllImport(LibraryName, EntryPoint = "flinch_classifier_destroy", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ClassifierDestroy(Context ctx, Classifier cls);

        [DllImport(LibraryName, EntryPoint = "flinch_classifier_check_library", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ClassifierCheckLibrary(Context ctx, Classifier cls, Library lib);

        // World

        [DllImport(LibraryName, EntryPoint = "flinch_default_world_def", CallingConvention = CallingConvention.Cdecl)]
        public static extern WorldDef DefaultWorldDef();

        [DllImport(LibraryName, EntryPoint = "flinch_world_create", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result WorldCreate(Context ctx, ref WorldDef def, out World outWorld);

        [DllImport(LibraryName, EntryPoint = "flinch_world_destroy", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result WorldDestroy(World world);

        [DllImport(LibraryName, EntryPoint = "flinch_world_step", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result WorldStep(World world, float dt);

        [DllImport(LibraryName, EntryPoint = "flinch_world_get_time", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result WorldGetTime(World world, out float outSeconds);

        /// <summary>outHasEvent: 1 when an event was written, 0 when the queue was empty.</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_world_poll_event", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result WorldPollEvent(World world, out Event outEvent, out int outHasEvent);

        // Character

        [DllImport(LibraryName, EntryPoint = "flinch_default_character_def", CallingConvention = CallingConvention.Cdecl)]
        public static extern CharacterDef DefaultCharacterDef();

        /// <summary>The arrays def points at must stay pinned during the call.</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_character_create", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result CharacterCreate(World world, ref CharacterDef def, out Character outCharacter);

        [DllImport(LibraryName, EntryPoint = "flinch_character_destroy", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result CharacterDestroy(World world, Character character);

        [DllImport(LibraryName, EntryPoint = "flinch_character_get_state", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result CharacterGetState(World world, Character character, out CharacterState outState);

        /// <summary>outJoints: null with jointCapacity 0 to query outJointCount.</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_character_get_pose", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result CharacterGetPose(World world, Character character, PoseSpace space,
            [Out] Transform[] outJoints, uint jointCapacity, out uint outJointCount);

        [DllImport(LibraryName, EntryPoint = "flinch_character_get_placement", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result CharacterGetPlacement(World world, Character character, out Transform outPlacement);

        [DllImport(LibraryName, EntryPoint = "flinch_character_set_placement", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result CharacterSetPlacement(World world, Character character, ref Transform placement);

        [DllImport(LibraryName, EntryPoint = "flinch_character_set_base_pose", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result CharacterSetBasePose(World world, Character character, [In] Transform[] joints,
            uint jointCount);

        [DllImport(LibraryName, EntryPoint = "flinch_character_set_animation_source", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result CharacterSetAnimationSource(World world, Character character, AnimationSource source);

        [DllImport(LibraryName, EntryPoint = "flinch_character_report_hit", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result CharacterReportHit(World world, Character character, uint hostJointIndex,
            ref Vec3 point, ref Vec3 impulse);

        // A body that falls gets up when the host says so (API 0.6)
        [DllImport(LibraryName, EntryPoint = "flinch_character_get_up", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result CharacterGetUp(World world, Character character);

        // Hit reactions (API 0.7)

        /// <summary>reactions: a library of the world's context; the null handle removes them.</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_character_set_reactions", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result CharacterSetReactions(World world, Character character, Library reactions);

        // Threats

        [DllImport(LibraryName, EntryPoint = "flinch_default_threat_def", CallingConvention = CallingConvention.Cdecl)]
        public static extern ThreatDef DefaultThreatDef();

        [DllImport(LibraryName, EntryPoint = "flinch_threat_spawn", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ThreatSpawn(World world, ref ThreatDef def, out Threat outThreat);

        [DllImport(LibraryName, EntryPoint = "flinch_threat_destroy", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ThreatDestroy(World world, Threat threat);

        [DllImport(LibraryName, EntryPoint = "flinch_threat_get_state", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ThreatGetState(World world, Threat threat, out ThreatState outState);

        // Threats the host flies (API 0.3)

        [DllImport(LibraryName, EntryPoint = "flinch_threat_spawn_hosted", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ThreatSpawnHosted(World world, ref ThreatDef def, ThreatContact contact,
            out Threat outThreat);

        [DllImport(LibraryName, EntryPoint = "flinch_threat_update", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ThreatUpdate(World world, Threat threat, ref Vec3 position, ref Vec3 velocity);

        [DllImport(LibraryName, EntryPoint = "flinch_character_report_threat_hit", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result CharacterReportThreatHit(World world, Character character, Threat threat,
            uint hostJointIndex, ref Vec3 point, ref Vec3 impulse);

        // Kinds of threat (API 0.5)

        /// <summary>outKind: owned by the classifier: PtrToStringUtf8.</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_classifier_get_kind", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ClassifierGetKind(Context ctx, Classifier cls, out IntPtr outKind);

        [DllImport(LibraryName, EntryPoint = "flinch_character_add_classifier", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result CharacterAddClassifier(World world, Character character, Classifier cls);

        /// <summary>kind: letters, digits, '_', '-' and '.' only, so any 8-bit marshalling is UTF-8.</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_threat_set_kind", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ThreatSetKind(World world, Threat threat,
            [MarshalAs(UnmanagedType.LPStr)] string kind);

        /// <summary>outKind: owned by the world: PtrToStringUtf8.</summary>
        [DllImport(LibraryName, EntryPoint = "flinch_threat_get_kind", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ThreatGetKind(World world, Threat threat, out IntPtr outKind);

        // A threat's own gravity (API 0.5)

        [DllImport(LibraryName, EntryPoint = "flinch_threat_set_gravity", CallingConvention = CallingConvention.Cdecl)]
        public static extern Result ThreatSetGravity(World world, Threat threat, float gravity);
    }

    // ---- helpers ----------------------------------------------------------------------------------

    /// <summary>
    /// NUL-terminated UTF-8 copies of strings in native memory and the array of their pointers, for
    /// CharacterDef.jointNames. Dispose it after Native.CharacterCreate.
    /// </summary>
    public sealed class Utf8StringArray : IDisposable
    {
        private IntPtr[] strings_;
        private IntPtr array_;

        public Utf8StringArray(string[] values)
        {
            strings_ = new IntPtr[values.Length];
            try
            {
                for (int i = 0; i < values.Length; ++i)
                {
                    byte[] bytes = Encoding.UTF8.GetBytes(values[i]);
                    strings_[i] = Marshal.AllocHGlobal(bytes.Length + 1);
                    Marshal.Copy(bytes, 0, strings_[i], bytes.Length);
                    Marshal.WriteByte(strings_[i], bytes.Length, 0);
                }
                array_ = Marshal.AllocHGlobal(IntPtr.Size * Math.Max(values.Length, 1));
                Marshal.Copy(strings_, 0, array_, values.Length);
            }
            catch
            {
                Dispose();
                throw;
            }
        }

        /// <summary>The const char* const* to pass.</summary>
        public IntPtr Pointer { get { return array_; } }

        public void Dispose()
        {
            if (strings_ != null)
            {
                foreach (IntPtr s in strings_)
                {
                    if (s != IntPtr.Zero) Marshal.FreeHGlobal(s);
                }
                strings_ = null;
            }
            if (array_ != IntPtr.Zero)
            {
                Marshal.FreeHGlobal(array_);
                array_ = IntPtr.Zero;
            }
        }
    }
}
