// SPDX-License-Identifier: MIT
// FlinchBindingTest: the C# binding (bindings/csharp/Flinch.cs) driven under Mono against the real
// libflinch.so, through the binding only, as a Unity host would use it.
//
//   1. layout: every struct's size and every field's offset and size equal what the C compiler
//      made of flinch.h (abi_layout's output), every enum has the C values and size, the
//      constants agree, and every DllImport's EntryPoint is its method's name in C;
//   2. a game: a context with the host's log and allocator hooks, the committed default library
//      and classifier, a world in Unity's axes, a character on the library's skeleton, a ball
//      thrown at its head and 2 s stepped at 60 Hz: it recognises the ball and anticipates, and
//      its pose leaves the idle that a character of a second world keeps;
//   3. the rest of the ABI once each (host-flown threats, kinds, gravity, host poses and
//      placement, reported hits, hit reactions) and its error paths (stale handles, uninitialised
//      defs, small buffers, versions), each with its result code and last-error message;
//   4. teardown: every object destroyed, every byte given to Flinch freed again.
//
// usage: mono FlinchBindingTest.exe <abi_layout.txt> <assets dir> <expected version string>
// Exits 0 when every check passes; 1, naming the failed check, otherwise.
using System;
using System.Collections.Generic;
using System.IO;
using System.Reflection;
using System.Runtime.InteropServices;
using Flinch;

internal sealed class CheckFailed : Exception
{
    public CheckFailed(string message) : base(message) { }
}

internal static class FlinchBindingTest
{
    private const float Dt = 1.0f / 60.0f;
    private static int checks_;

    private static void Check(bool ok, string what)
    {
        ++checks_;
        if (!ok) throw new CheckFailed(what);
    }

    private static string LastError(Context ctx)
    {
        return Native.PtrToStringUtf8(Native.ContextLastError(ctx));
    }

    private static void Ok(Result result, Context ctx, string what)
    {
        Check(result == Result.Ok, what + " returned " + result + ": " + LastError(ctx));
    }

    private static void Fails(Result result, Result expected, Context ctx, string what, string message)
    {
        Check(result == expected, what + " returned " + result + ", not " + expected);
        string error = LastError(ctx);
        Check(error.Contains(message), what + ": the last error \"" + error + "\" does not say \"" + message + "\"");
        Check(lastErrorLogged_ == error, what + ": the log callback got \"" + lastErrorLogged_ + "\", not the last error");
    }

    private static int Main(string[] args)
    {
        if (args.Length != 3)
        {
            Console.Error.WriteLine("usage: mono FlinchBindingTest.exe <abi_layout.txt> <assets dir> <version>");
            return 2;
        }
        DateTime start = DateTime.UtcNow;
        try
        {
            CheckLayout(args[0]);
            CheckVersion(args[2]);
            RunGame(args[1]);
        }
        catch (CheckFailed e)
        {
            Console.Error.WriteLine("FlinchBindingTest: FAILED: " + e.Message);
            return 1;
        }
        catch (DllNotFoundException e)
        {
            Console.Error.WriteLine("FlinchBindingTest: FAILED: libflinch.so was not found (put its directory on " +
                "LD_LIBRARY_PATH): " + e.Message);
            return 1;
        }
        catch (Exception e)
        {
            // EntryPointNotFoundException, MarshalDirectiveException, ...
            Console.Error.WriteLine("FlinchBindingTest: FAILED with an exception: " + e);
            return 1;
        }
        Console.WriteLine("FlinchBindingTest: all {0} checks passed in {1:F2} s", checks_,
            (DateTime.UtcNow - start).TotalSeconds);
        return 0;
    }

    // ---- 1. layout ---------------------------------------------------------------------------------

    // "context_def" -> "ContextDef", "ERROR_INVALID_HANDLE" -> "ErrorInvalidHandle".
    private static string Pascal(string snake)
    {
        var result = new System.Text.StringBuilder();
        foreach (string part in snake.Split('_'))
        {
            if (part.Length == 0) continue;
            result.Append(char.ToUpperInvariant(part[0]));
            result.Append(part.Substring(1).ToLowerInvariant());
        }
        return result.ToString();
    }

    // "api_version" -> "apiVersion".
    private static string Camel(string snake)
    {
        string pascal = Pascal(snake);
        return char.ToLowerInvariant(pascal[0]) + pascal.Substring(1);
    }

    // "WorldPollEvent" -> "world_poll_event".
    private static string Snake(string pascal)
    {
        var result = new System.Text.StringBuilder();
        for (int i = 0; i < pascal.Length; ++i)
        {
            if (char.IsUpper(pascal[i]) && i > 0) result.Append('_');
            result.Append(char.ToLowerInvariant(pascal[i]));
        }
        return result.ToString();
    }

    private static Type BindingType(string cName)
    {
        Check(cName.StartsWith("flinch_"), cName + " has no flinch_ prefix");
        Type t = typeof(Native).Assembly.GetType("Flinch." + Pascal(cName.Substring("flinch_".Length)));
        Check(t != null, "Flinch.cs has no type for " + cName + " (expected Flinch." +
            Pascal(cName.Substring("flinch_".Length)) + ")");
        return t;
    }

    private static int UnmanagedSize(Type t)
    {
        return Marshal.SizeOf(t.IsEnum ? Enum.GetUnderlyingType(t) : t);
    }

    private sealed class CStruct
    {
        public int size;
        public readonly List<string[]> fields = new List<string[]>();  // name, offset, size
    }

    private sealed class CEnum
    {
        public int size;
        public string prefix;
        public readonly List<KeyValuePair<string, long>> values = new List<KeyValuePair<string, long>>();
    }

    private static void CheckLayout(string path)
    {
        var structs = new Dictionary<string, CStruct>();
        var enums = new Dictionary<string, CEnum>();
        var constants = new Dictionary<string, long>();
        var callbacks = new Dictionary<string, int>();
        foreach (string line in File.ReadAllLines(path))
        {
            string[] f = line.Split(' ');
            if (f[0] == "const" && f.Length == 3) constants[f[1]] = long.Parse(f[2]);
            else if (f[0] == "struct" && f.Length == 3) structs[f[1]] = new CStruct { size = int.Parse(f[2]) };
            else if (f[0] == "field" && f.Length == 5) structs[f[1]].fields.Add(new[] { f[2], f[3], f[4] });
            else if (f[0] == "enum" && f.Length == 4) enums[f[1]] = new CEnum { size = int.Parse(f[2]), prefix = f[3] };
            else if (f[0] == "value" && f.Length == 4)
                enums[f[1]].values.Add(new KeyValuePair<string, long>(f[2], long.Parse(f[3])));
            else if (f[0] == "callback" && f.Length == 3) callbacks[f[1]] = int.Parse(f[2]);
            else Check(false, path + ": cannot read the line \"" + line + "\"");
        }
        Check(structs.Count >= 12 && enums.Count >= 9 && callbacks.Count == 3, path + " is incomplete");

        var mirrored = new Dictionary<Type, bool> { { typeof(Vec3), true }, { typeof(Quat), true } };
        int fieldCount = 0;
        foreach (KeyValuePair<string, CStruct> s in structs)
        {
            Type t = BindingType(s.Key);
            mirrored[t] = true;
            Check(t.IsValueType && !t.IsEnum && t.IsLayoutSequential, t + " is not a sequential struct");
            int size = Marshal.SizeOf(t);
            Check(size == s.Value.size, "Marshal.SizeOf(" + t + ") is " + size + ", sizeof(" + s.Key + ") is " + s.Value.size);
            // Blittable: the runtime pins it as it is (it refuses a struct with managed references).
            GCHandle.Alloc(Activator.CreateInstance(t), GCHandleType.Pinned).Free();
            FieldInfo[] fields = t.GetFields(BindingFlags.Instance | BindingFlags.Public | BindingFlags.NonPublic);
            Check(fields.Length == s.Value.fields.Count, t + " has " + fields.Length + " fields, " + s.Key + " has " +
                s.Value.fields.Count);
            foreach (string[] cf in s.Value.fields)
            {
                string name = Camel(cf[0]);
                FieldInfo field = t.GetField(name, BindingFlags.Instance | BindingFlags.Public);
                Check(field != null, t + " has no public field " + name + " for " + s.Key + "." + cf[0]);
                int offset = Marshal.OffsetOf(t, name).ToInt32();
                Check(offset == int.Parse(cf[1]), t + "." + name + " is at offset " + offset + ", " + s.Key + "." +
                    cf[0] + " at " + cf[1]);
                int fieldSize = UnmanagedSize(field.FieldType);
                Check(fieldSize == int.Parse(cf[2]), t + "." + name + " is " + fieldSize + " bytes, " + s.Key + "." +
                    cf[0] + " " + cf[2]);
                ++fieldCount;
            }
        }
        Check(Marshal.SizeOf(typeof(Vec3)) == 3 * sizeof(float) && Marshal.SizeOf(typeof(Quat)) == 4 * sizeof(float),
            "Vec3 or Quat is not float[3] or float[4]");

        int valueCount = 0;
        foreach (KeyValuePair<string, CEnum> e in enums)
        {
            Type t = BindingType(e.Key);
            mirrored[t] = true;
            Check(t.IsEnum, t + " is not an enum");
            Check(UnmanagedSize(t) == e.Value.size, t + " is " + UnmanagedSize(t) + " bytes, " + e.Key + " " + e.Value.size);
            Check(Enum.GetNames(t).Length == e.Value.values.Count, t + " has " + Enum.GetNames(t).Length +
                " members, " + e.Key + " has " + e.Value.values.Count);
            foreach (KeyValuePair<string, long> v in e.Value.values)
            {
                Check(v.Key.StartsWith(e.Value.prefix), v.Key + " does not start with " + e.Value.prefix);
                string name = Pascal(v.Key.Substring(e.Value.prefix.Length));
                Check(Enum.IsDefined(t, name), t + " has no member " + name + " for " + v.Key);
                long value = Convert.ToInt64(Enum.Parse(t, name));
                Check(value == v.Value, t + "." + name + " is " + value + ", " + v.Key + " is " + v.Value);
                ++valueCount;
            }
        }
        foreach (KeyValuePair<string, long> c in constants)
        {
            string name = Pascal(c.Key.Substring("FLINCH_".Length));
            FieldInfo field = typeof(Constants).GetField(name, BindingFlags.Public | BindingFlags.Static);
            Check(field != null && field.IsLiteral, "Flinch.Constants has no const " + name + " for " + c.Key);
            long value = Convert.ToInt64(field.GetRawConstantValue());
            Check(value == c.Value, "Constants." + name + " is " + value + ", " + c.Key + " is " + c.Value);
        }
        foreach (KeyValuePair<string, int> c in callbacks)
        {
            Type t = BindingType(c.Key);
            mirrored[t] = true;
            Check(typeof(Delegate).IsAssignableFrom(t), t + " is not a delegate type");
            var convention = (UnmanagedFunctionPointerAttribute)Attribute.GetCustomAttribute(t,
                typeof(UnmanagedFunctionPointerAttribute));
            Check(convention != null && convention.CallingConvention == CallingConvention.Cdecl,
                t + " is not [UnmanagedFunctionPointer(CallingConvention.Cdecl)]");
            Check(IntPtr.Size == c.Value, "a function pointer is " + c.Value + " bytes, IntPtr " + IntPtr.Size);
        }
        // The other way round: nothing in the binding that flinch.h does not have.
        foreach (Type t in typeof(Native).Assembly.GetTypes())
        {
            if (t.Namespace != "Flinch" || !t.IsPublic) continue;
            if (!t.IsValueType && !typeof(Delegate).IsAssignableFrom(t)) continue;
            Check(mirrored.ContainsKey(t), t + " mirrors nothing in flinch.h (abi_layout lists no flinch_" +
                Snake(t.Name) + ")");
        }

        // Every DllImport: the library, the C calling convention, and the C name of its method.
        int imports = 0;
        var entryPoints = new Dictionary<string, bool>();
        foreach (MethodInfo m in typeof(Native).GetMethods(BindingFlags.Public | BindingFlags.Static))
        {
            if ((m.Attributes & MethodAttributes.PinvokeImpl) == 0) continue;
            var import = (DllImportAttribute)Attribute.GetCustomAttribute(m, typeof(DllImportAttribute));
            Check(import != null, "Native." + m.Name + " has no readable DllImport");
            Check(import.Value == Native.LibraryName, "Native." + m.Name + " imports from " + import.Value);
            Check(import.CallingConvention == CallingConvention.Cdecl, "Native." + m.Name + " is not Cdecl");
            Check(import.EntryPoint == "flinch_" + Snake(m.Name), "Native." + m.Name + " calls " + import.EntryPoint +
                ", not flinch_" + Snake(m.Name));
            entryPoints[import.EntryPoint] = true;
            ++imports;
        }
        // That they are exactly flinch.h's functions, exported by libflinch.so, is csharp_binding_complete's.
        Console.WriteLine("layout: {0} structs ({1} fields), {2} enums ({3} values), {4} constants, {5} callbacks " +
            "match the C compiler's; {6} DllImports of {7} functions", structs.Count, fieldCount, enums.Count,
            valueCount, constants.Count, callbacks.Count, imports, entryPoints.Count);
    }

    private static void CheckVersion(string expected)
    {
        string version = Native.PtrToStringUtf8(Native.GetVersionString());
        Check(version == expected, "flinch_get_version_string is \"" + version + "\", not \"" + expected + "\"");
        uint api = Native.GetVersion();
        Check(api >> 16 == Constants.ApiVersionMajor && (api & 0xffff) >= Constants.ApiVersionMinor,
            "flinch_get_version is " + api + ", Flinch.cs was written for " + Constants.ApiVersion);
        foreach (Result r in Enum.GetValues(typeof(Result)))
        {
            string name = Native.PtrToStringUtf8(Native.ResultString(r));
            Check(Pascal(name.Substring("FLINCH_".Length)) == r.ToString(), "flinch_result_string(" + (int)r + ") is " + name);
        }
        Check(Native.PtrToStringUtf8(Native.ResultString((Result)99)) == "FLINCH_ERROR_UNKNOWN",
            "flinch_result_string(99) is not FLINCH_ERROR_UNKNOWN");
        Console.WriteLine("version: libflinch {0}, API {1}.{2}", version, api >> 16, api & 0xffff);
    }

    // ---- the host's hooks: static methods, as IL2CPP wants them, kept alive in static fields ------

    private static readonly LogFn logFn_ = OnLog;
    private static readonly AllocFn allocFn_ = OnAlloc;
    private static readonly FreeFn freeFn_ = OnFree;
    private static string lastErrorLogged_ = "";
    private static int messagesLogged_;
    private static string hookProblem_;

    private sealed class HostHeap
    {
        public struct Block
        {
            public IntPtr raw;
            public ulong size;
            public ulong alignment;
        }

        public readonly Dictionary<long, Block> live = new Dictionary<long, Block>();
        public long allocations;
        public long frees;
    }

    private static HostHeap HeapOf(IntPtr userData)
    {
        return (HostHeap)GCHandle.FromIntPtr(userData).Target;
    }

    private static void OnLog(IntPtr userData, LogLevel level, IntPtr message)
    {
        // Nothing may throw back into Flinch.
        try
        {
            if (!(GCHandle.FromIntPtr(userData).Target is HostHeap)) hookProblem_ = "log: the wrong user_data";
            ++messagesLogged_;
            if (level == LogLevel.Error) lastErrorLogged_ = Native.PtrToStringUtf8(message);
        }
        catch (Exception e)
        {
            hookProblem_ = "log: " + e.Message;
        }
    }

    private static IntPtr OnAlloc(IntPtr userData, UIntPtr size, UIntPtr alignment)
    {
        try
        {
            HostHeap heap = HeapOf(userData);
            ulong s = size.ToUInt64(), a = alignment.ToUInt64();
            if (s == 0 || a == 0 || (a & (a - 1)) != 0)
            {
                hookProblem_ = "alloc: size " + s + ", alignment " + a;
                return IntPtr.Zero;
            }
            IntPtr raw = Marshal.AllocHGlobal(new IntPtr((long)(s + a)));
            long aligned = (raw.ToInt64() + (long)a - 1) & ~((long)a - 1);
            heap.live[aligned] = new HostHeap.Block { raw = raw, size = s, alignment = a };
            ++heap.allocations;
            return new IntPtr(aligned);
        }
        catch (Exception e)
        {
            hookProblem_ = "alloc: " + e.Message;
            return IntPtr.Zero;
        }
    }

    private static void OnFree(IntPtr userData, IntPtr ptr, UIntPtr size, UIntPtr alignment)
    {
        try
        {
            HostHeap heap = HeapOf(userData);
            HostHeap.Block block;
            if (!heap.live.TryGetValue(ptr.ToInt64(), out block))
            {
                hookProblem_ = "free: a pointer that alloc did not return";
                return;
            }
            if (block.size != size.ToUInt64() || block.alignment != alignment.ToUInt64())
            {
                hookProblem_ = "free: size " + size + ", alignment " + alignment + " for an allocation of " +
                    block.size + ", " + block.alignment;
            }
            heap.live.Remove(ptr.ToInt64());
            ++heap.frees;
            Marshal.FreeHGlobal(block.raw);
        }
        catch (Exception e)
        {
            hookProblem_ = "free: " + e.Message;
        }
    }

    // ---- 2. a game ---------------------------------------------------------------------------------

    private static bool Same(Character a, Character b) { return a.index == b.index && a.generation == b.generation; }
    private static bool Same(Threat a, Threat b) { return a.index == b.index && a.generation == b.generation; }

    private static string ClipName(Context ctx, Library lib, uint clip)
    {
        UIntPtr length;
        Ok(Native.LibraryClipName(ctx, lib, clip, null, UIntPtr.Zero, out length), ctx, "flinch_library_clip_name (query)");
        var buffer = new byte[(int)length.ToUInt64() + 1];
        Ok(Native.LibraryClipName(ctx, lib, clip, buffer, new UIntPtr((uint)buffer.Length), out length), ctx,
            "flinch_library_clip_name");
        Check(buffer[buffer.Length - 1] == 0, "flinch_library_clip_name wrote no NUL");
        return System.Text.Encoding.UTF8.GetString(buffer, 0, (int)length.ToUInt64());
    }

    private static string JointName(Context ctx, Library lib, uint joint)
    {
        UIntPtr length;
        Ok(Native.LibraryJointName(ctx, lib, joint, null, UIntPtr.Zero, out length), ctx, "flinch_library_joint_name (query)");
        var buffer = new byte[(int)length.ToUInt64() + 1];
        Ok(Native.LibraryJointName(ctx, lib, joint, buffer, new UIntPtr((uint)buffer.Length), out length), ctx,
            "flinch_library_joint_name");
        return System.Text.Encoding.UTF8.GetString(buffer, 0, (int)length.ToUInt64());
    }

    private static Transform[] Pose(World world, Character character, PoseSpace space, uint count, Context ctx)
    {
        var pose = new Transform[count];
        uint written;
        Ok(Native.CharacterGetPose(world, character, space, pose, count, out written), ctx, "flinch_character_get_pose");
        Check(written == count, "flinch_character_get_pose gave " + written + " joints, not " + count);
        return pose;
    }

    private static float Distance(Vec3 a, Vec3 b)
    {
        float x = a.x - b.x, y = a.y - b.y, z = a.z - b.z;
        return (float)Math.Sqrt(x * x + y * y + z * z);
    }

    // The largest distance between the same joint of two model-space poses. [m]
    private static float Apart(Transform[] a, Transform[] b)
    {
        float most = 0.0f;
        for (int j = 0; j < a.Length; ++j) most = Math.Max(most, Distance(a[j].translation, b[j].translation));
        return most;
    }

    private static List<Event> Poll(World world, Context ctx)
    {
        return PollNamed(world, ctx).ConvertAll(p => p.e);
    }

    // An event with its names, copied as it is polled: they are valid until the next poll.
    private struct Polled
    {
        public Event e;
        public string clip;
        public string segment;
    }

    private static List<Polled> PollNamed(World world, Context ctx)
    {
        var events = new List<Polled>();
        while (true)
        {
            Event e;
            int has;
            Ok(Native.WorldPollEvent(world, out e, out has), ctx, "flinch_world_poll_event");
            if (has == 0)
            {
                Check(e.type == EventType.None && e.GetClipName() == "", "an empty poll wrote an event");
                return events;
            }
            Check(has == 1, "flinch_world_poll_event wrote has_event " + has);
            events.Add(new Polled { e = e, clip = e.GetClipName(), segment = e.GetSegmentName() });
        }
    }

    private static void RunGame(string assets)
    {
        byte[] libraryBytes = File.ReadAllBytes(Path.Combine(assets, "default.flib"));
        byte[] classifierBytes = File.ReadAllBytes(Path.Combine(assets, "default.fcls"));
        byte[] rockBytes = File.ReadAllBytes(Path.Combine(assets, "rock.fcls"));
        byte[] reactionsBytes = File.ReadAllBytes(Path.Combine(assets, "reactions.flib"));

        // A context that fails: a newer major API version, and no context to hold the message.
        ContextDef def = Native.DefaultContextDef();
        Check(def.apiVersion == Constants.ApiVersion && def.logLevel == LogLevel.Warning && def.log == IntPtr.Zero &&
            def.alloc == IntPtr.Zero && def.free == IntPtr.Zero && def.userData == IntPtr.Zero,
            "flinch_default_context_def did not come back with its defaults");
        ContextDef newer = def;
        newer.apiVersion = (Constants.ApiVersionMajor + 1) << 16;
        Context refused;
        Check(Native.ContextCreate(ref newer, out refused) == Result.ErrorWrongVersion && refused.IsNull,
            "flinch_context_create took API version " + newer.apiVersion);
        string createError = Native.PtrToStringUtf8(Native.LastCreateError());
        Check(createError.Contains("version"), "flinch_last_create_error is \"" + createError + "\"");

        // The context, with the host's hooks.
        var heap = new HostHeap();
        GCHandle heapHandle = GCHandle.Alloc(heap);
        def.log = Marshal.GetFunctionPointerForDelegate(logFn_);
        def.logLevel = LogLevel.Info;
        def.alloc = Marshal.GetFunctionPointerForDelegate(allocFn_);
        def.free = Marshal.GetFunctionPointerForDelegate(freeFn_);
        def.userData = GCHandle.ToIntPtr(heapHandle);
        Context ctx;
        Check(Native.ContextCreate(ref def, out ctx) == Result.Ok && !ctx.IsNull,
            "flinch_context_create: " + Native.PtrToStringUtf8(Native.LastCreateError()));
        Check(heap.allocations > 0, "the context allocated nothing through the host's alloc");
        Check(LastError(ctx) == "", "a new context has a last error");

        // The library (from managed bytes) and the classifiers (from native memory).
        Library library;
        Ok(Native.LibraryLoad(ctx, libraryBytes, new UIntPtr((uint)libraryBytes.Length), out library), ctx,
            "flinch_library_load");
        Classifier classifier, rock;
        IntPtr native = Marshal.AllocHGlobal(classifierBytes.Length);
        try
        {
            Marshal.Copy(classifierBytes, 0, native, classifierBytes.Length);
            Ok(Native.ClassifierLoad(ctx, native, new UIntPtr((uint)classifierBytes.Length), out classifier), ctx,
                "flinch_classifier_load");
        }
        finally
        {
            Marshal.FreeHGlobal(native);
        }
        Ok(Native.ClassifierLoad(ctx, rockBytes, new UIntPtr((uint)rockBytes.Length), out rock), ctx,
            "flinch_classifier_load (rock)");
        // The hit reactions: a clip library of their own (API 0.7).
        Library reactions;
        Ok(Native.LibraryLoad(ctx, reactionsBytes, new UIntPtr((uint)reactionsBytes.Length), out reactions), ctx,
            "flinch_library_load (reactions)");
        Ok(Native.ClassifierCheckLibrary(ctx, classifier, library), ctx, "flinch_classifier_check_library");
        Check(messagesLogged_ > 0, "nothing was logged at LogLevel.Info");
        IntPtr kind;
        Ok(Native.ClassifierGetKind(ctx, classifier, out kind), ctx, "flinch_classifier_get_kind");
        Check(Native.PtrToStringUtf8(kind) == "ball", "the default classifier's kind is " + Native.PtrToStringUtf8(kind));
        Ok(Native.ClassifierGetKind(ctx, rock, out kind), ctx, "flinch_classifier_get_kind (rock)");
        Check(Native.PtrToStringUtf8(kind) == "rock", "rock.fcls's kind is " + Native.PtrToStringUtf8(kind));

        uint clipCount, jointCount;
        Ok(Native.LibraryClipCount(ctx, library, out clipCount), ctx, "flinch_library_clip_count");
        Check(clipCount > 100, "the default library has " + clipCount + " clips");
        string firstClip = ClipName(ctx, library, 0);
        Check(firstClip.Length > 0, "clip 0 has no name");
        float duration;
        Ok(Native.LibraryClipDuration(ctx, library, 0, out duration), ctx, "flinch_library_clip_duration");
        Check(duration > 0.0f && duration < 60.0f, "clip " + firstClip + " lasts " + duration + " s");
        // A buffer one byte short: refused, and no partial name.
        var shortBuffer = new byte[firstClip.Length];
        for (int i = 0; i < shortBuffer.Length; ++i) shortBuffer[i] = (byte)'x';
        UIntPtr needed;
        Fails(Native.LibraryClipName(ctx, library, 0, shortBuffer, new UIntPtr((uint)shortBuffer.Length), out needed),
            Result.ErrorBufferTooSmall, ctx, "flinch_library_clip_name with a short buffer", "flinch_library_clip_name");
        Check(needed.ToUInt64() == (ulong)firstClip.Length && shortBuffer[0] == 0,
            "a short buffer did not get an empty string and the length");
        Fails(Native.LibraryClipDuration(ctx, library, clipCount, out duration), Result.ErrorInvalidArgument, ctx,
            "flinch_library_clip_duration past the last clip", "flinch_library_clip_duration");

        Ok(Native.LibraryJointCount(ctx, library, out jointCount), ctx, "flinch_library_joint_count");
        Check(jointCount == Constants.RoleCount, "the library's skeleton has " + jointCount + " joints");
        var names = new string[jointCount];
        for (uint j = 0; j < jointCount; ++j) names[j] = JointName(ctx, library, j);
        Check(names[(int)Role.Head] == "head" && names[(int)Role.UpperArmL] == "upper_arm_l",
            "the joints are not named by role: " + string.Join(", ", names));

        // The worlds: Unity's axes. The game's and a reference world where nothing is thrown.
        WorldDef worldDef = Native.DefaultWorldDef();
        Check(worldDef.axes == Axes.Flinch && Math.Abs(worldDef.physicsStep - 1.0f / 240.0f) < 1e-7f &&
                  worldDef.verifyBudgetUs == 1000.0f,
            "flinch_default_world_def did not come back with its defaults");
        worldDef.axes = Axes.Unity;
        World world, reference, tour;
        Ok(Native.WorldCreate(ctx, ref worldDef, out world), ctx, "flinch_world_create");
        Ok(Native.WorldCreate(ctx, ref worldDef, out reference), ctx, "flinch_world_create (reference)");
        Ok(Native.WorldCreate(ctx, ref worldDef, out tour), ctx, "flinch_world_create (tour)");
        var uninitialised = new WorldDef { axes = Axes.Unity, physicsStep = 1.0f / 240.0f };
        World never;
        Fails(Native.WorldCreate(ctx, ref uninitialised, out never), Result.ErrorUninitializedDef, ctx,
            "flinch_world_create with a def not from flinch_default_world_def", "flinch_world_create");
        Check(never.IsNull, "a refused world is not the null handle");

        // The library's own skeleton in Unity's axes stands in for the game's rig.
        uint skeletonCount;
        Ok(Native.LibrarySkeleton(ctx, library, Axes.Unity, null, null, 0, out skeletonCount), ctx,
            "flinch_library_skeleton (query)");
        Check(skeletonCount == jointCount, "flinch_library_skeleton counts " + skeletonCount + " joints");
        var parents = new int[jointCount];
        var bindPose = new Transform[jointCount];
        Ok(Native.LibrarySkeleton(ctx, library, Axes.Unity, parents, bindPose, jointCount, out skeletonCount), ctx,
            "flinch_library_skeleton");
        Check(parents[0] == -1 && parents[(int)Role.Head] == (int)Role.Neck, "the skeleton's parents are wrong");
        Check(bindPose[0].translation.y > 0.8f && bindPose[0].translation.y < 1.2f && Math.Abs(bindPose[0].rotation.w) > 0.0f,
            "the pelvis's bind translation is " + bindPose[0].translation.y);

        CharacterDef characterDef = Native.DefaultCharacterDef();
        Check(characterDef.anticipate == 1 && characterDef.seed == 1 && Math.Abs(characterDef.recognitionHorizon - 1.6f) < 1e-6f &&
            characterDef.jointNames == IntPtr.Zero && characterDef.library.IsNull,
            "flinch_default_character_def did not come back with its defaults");
        characterDef.library = library;
        characterDef.classifier = classifier;
        characterDef.jointCount = jointCount;
        Character character, idler, toured;
        using (var jointNames = new Utf8StringArray(names))
        {
            GCHandle parentsPin = GCHandle.Alloc(parents, GCHandleType.Pinned);
            GCHandle bindPin = GCHandle.Alloc(bindPose, GCHandleType.Pinned);
            try
            {
                characterDef.jointNames = jointNames.Pointer;
                characterDef.jointParents = parentsPin.AddrOfPinnedObject();
                characterDef.bindPose = bindPin.AddrOfPinnedObject();
                Ok(Native.CharacterCreate(world, ref characterDef, out character), ctx, "flinch_character_create");
                Ok(Native.CharacterCreate(reference, ref characterDef, out idler), ctx, "flinch_character_create (reference)");
                Ok(Native.CharacterCreate(tour, ref characterDef, out toured), ctx, "flinch_character_create (tour)");
            }
            finally
            {
                bindPin.Free();
                parentsPin.Free();
            }
        }

        // A ball from 4 m in front (+Z, Unity's forward), at head height, arriving in 0.5 s.
        ThreatDef ball = Native.DefaultThreatDef();
        Check(Math.Abs(ball.mass - 0.45f) < 1e-6f && Math.Abs(ball.radius - 0.11f) < 1e-6f &&
            Math.Abs(ball.restitution - 0.6f) < 1e-6f, "flinch_default_threat_def did not come back with its defaults");
        const float flight = 0.5f;
        ball.position = new Vec3(0.0f, 1.5f, 4.0f);
        ball.velocity = new Vec3(0.0f, (1.62f - 1.5f) / flight + 0.5f * 9.81f * flight, -4.0f / flight);
        Threat threat;
        Ok(Native.ThreatSpawn(world, ref ball, out threat), ctx, "flinch_threat_spawn");
        ThreatState state;
        Ok(Native.ThreatGetState(world, threat, out state), ctx, "flinch_threat_get_state");
        Check(state.inFlight == 1 && Distance(state.position, ball.position) < 1e-5f &&
            Distance(state.velocity, ball.velocity) < 1e-5f, "the spawned ball's state is not its def's");

        bool recognised = false, anticipated = false, anticipating = false;
        float apartBeforeRecognition = 0.0f, apartAnticipating = 0.0f;
        string clip = "", segment = "";
        var seen = new List<string>();
        for (int frame = 0; frame < 120; ++frame)
        {
            Ok(Native.WorldStep(world, Dt), ctx, "flinch_world_step");
            Ok(Native.WorldStep(reference, Dt), ctx, "flinch_world_step (reference)");
            foreach (Event e in Poll(world, ctx))
            {
                seen.Add(e.type.ToString());
                Check(Same(e.character, character), e.type + " names another character");
                if (e.type == EventType.ThreatRecognised || e.type == EventType.AnticipationStarted)
                {
                    Check(Same(e.threat, threat), e.type + " names another threat");
                    Check(e.time > 0.0f && e.time <= (frame + 1) * Dt + 1e-4f, e.type + " at " + e.time + " s");
                }
                if (e.type == EventType.ThreatRecognised) recognised = true;
                if (e.type == EventType.AnticipationStarted)
                {
                    anticipated = true;
                    clip = e.GetClipName();
                    segment = e.GetSegmentName();
                    Check(e.clipIndex >= 0 && e.clipIndex < clipCount && clip == ClipName(ctx, library, (uint)e.clipIndex),
                        "the anticipation's clip " + e.clipIndex + " is named \"" + clip + "\"");
                }
            }
            Check(Poll(reference, ctx).Count == 0, "the reference world, with no ball, had events");
            CharacterState now;
            Ok(Native.CharacterGetState(world, character, out now), ctx, "flinch_character_get_state");
            float apart = Apart(Pose(world, character, PoseSpace.Model, jointCount, ctx),
                Pose(reference, idler, PoseSpace.Model, jointCount, ctx));
            if (!recognised) apartBeforeRecognition = Math.Max(apartBeforeRecognition, apart);
            if (now == CharacterState.Anticipating)
            {
                anticipating = true;
                apartAnticipating = Math.Max(apartAnticipating, apart);
            }
        }
        float time;
        Ok(Native.WorldGetTime(world, out time), ctx, "flinch_world_get_time");
        Check(Math.Abs(time - 2.0f) < 0.01f, "the world's time after 120 steps of 1/60 s is " + time);
        Check(recognised, "no ThreatRecognised event in 2 s; events: " + string.Join(", ", seen));
        Check(anticipated, "no AnticipationStarted event in 2 s; events: " + string.Join(", ", seen));
        Check(anticipating, "the character was never Anticipating");
        Check(apartBeforeRecognition < 1e-4f, "before it saw the ball, the character was " + apartBeforeRecognition +
            " m from the reference's idle");
        Check(apartAnticipating > 0.05f, "while it anticipated, the character moved only " + apartAnticipating +
            " m from the idle");
        Console.WriteLine("game: the character anticipated the ball at its {0} with {1}, its pose {2:F3} m from the " +
            "idle (events: {3})", segment, clip, apartAnticipating, string.Join(", ", seen));

        // The ball, destroyed twice: the second time its handle is stale.
        Ok(Native.ThreatDestroy(world, threat), ctx, "flinch_threat_destroy");
        Fails(Native.ThreatDestroy(world, threat), Result.ErrorInvalidHandle, ctx, "flinch_threat_destroy again",
            "flinch_threat_destroy: threat handle");
        Check(LastError(ctx).Contains("stale (the threat was destroyed)"), "the last error is \"" + LastError(ctx) + "\"");
        Fails(Native.ThreatGetState(world, threat, out state), Result.ErrorInvalidHandle, ctx,
            "flinch_threat_get_state on a destroyed ball", "stale");
        Fails(Native.WorldStep(world, -1.0f), Result.ErrorInvalidArgument, ctx, "flinch_world_step(-1)",
            "flinch_world_step");

        // A hit the host's physics reports, with no threat, to a character with hit reactions.
        Ok(Native.CharacterSetReactions(reference, idler, reactions), ctx, "flinch_character_set_reactions");
        Fails(Native.CharacterSetReactions(reference, idler, new Library { index = 77, generation = 5 }),
            Result.ErrorInvalidHandle, ctx, "flinch_character_set_reactions with an invalid library",
            "flinch_character_set_reactions");
        Fails(Native.LibraryDestroy(ctx, reactions), Result.ErrorInvalidArgument, ctx,
            "flinch_library_destroy of the reactions while a character uses them", "flinch_library_destroy");
        var head = new Vec3(0.0f, 1.6f, 0.1f);
        var push = new Vec3(0.0f, 0.0f, -1.0f);
        Ok(Native.CharacterReportHit(reference, idler, (uint)Role.Head, ref head, ref push), ctx,
            "flinch_character_report_hit");
        Ok(Native.WorldStep(reference, Dt), ctx, "flinch_world_step (reference)");
        List<Polled> reported = PollNamed(reference, ctx);
        Check(reported.Count >= 1 && reported[0].e.type == EventType.HostHit && Same(reported[0].e.character, idler) &&
            reported[0].e.threat.IsNull && reported[0].segment == "head",
            "flinch_character_report_hit made no HostHit on the head with no threat");
        Fails(Native.CharacterReportHit(reference, idler, jointCount, ref head, ref push), Result.ErrorInvalidArgument, ctx,
            "flinch_character_report_hit on a joint past the last", "flinch_character_report_hit");
        // The default classifier holds the body in place: nothing knocks it down to get up from.
        Fails(Native.CharacterGetUp(reference, idler), Result.ErrorInvalidArgument, ctx,
            "flinch_character_get_up on a character that is not down", "flinch_character_get_up");
        // Once the contact is over, the character plays a reaction to the hit on its head from the
        // front: among the events of the hit's step, or of a later one.
        var afterHit = new List<string>();
        Polled reaction = new Polled();
        bool reacted = false;
        for (int frame = 0; frame < 90 && !reacted; ++frame)
        {
            if (frame > 0)
            {
                Ok(Native.WorldStep(reference, Dt), ctx, "flinch_world_step (reference)");
                reported = PollNamed(reference, ctx);
            }
            foreach (Polled p in reported)
            {
                afterHit.Add(p.e.type.ToString());
                if (p.e.type == EventType.Reaction && !reacted)
                {
                    reaction = p;
                    reacted = true;
                }
            }
        }
        Check(reacted, "no Reaction event in 1.5 s after the reported hit; events: " + string.Join(", ", afterHit));
        uint reactionCount;
        Ok(Native.LibraryClipCount(ctx, reactions, out reactionCount), ctx, "flinch_library_clip_count (reactions)");
        Check(Same(reaction.e.character, idler) && reaction.e.threat.IsNull && reaction.clip.Length > 0 &&
            reaction.e.clipIndex >= 0 && reaction.e.clipIndex < reactionCount &&
            reaction.clip == ClipName(ctx, reactions, (uint)reaction.e.clipIndex),
            "the Reaction's clip " + reaction.e.clipIndex + " \"" + reaction.clip + "\" is not of the reactions library");
        Check(reaction.clip.StartsWith("recoil_head") && reaction.segment == "head",
            "a hit on the head from the front played \"" + reaction.clip + "\" at the \"" + reaction.segment + "\"");
        Console.WriteLine("reactions: a reported hit on the head played {0} (events: {1})", reaction.clip,
            string.Join(", ", afterHit));
        // The null handle removes them: the library is free to go.
        Ok(Native.CharacterSetReactions(reference, idler, new Library()), ctx, "flinch_character_set_reactions (null)");
        Ok(Native.LibraryDestroy(ctx, reactions), ctx, "flinch_library_destroy (reactions)");
        Fails(Native.CharacterSetReactions(reference, idler, reactions), Result.ErrorInvalidHandle, ctx,
            "flinch_character_set_reactions with a destroyed library", "stale");

        // ---- 3. the rest of the ABI, in the tour world ---------------------------------------------

        // The host animates the character: it passes the host's pose through, bit for bit.
        Transform[] hostPose = Pose(tour, toured, PoseSpace.Local, jointCount, ctx);
        Ok(Native.CharacterSetBasePose(tour, toured, hostPose, jointCount), ctx, "flinch_character_set_base_pose");
        Ok(Native.CharacterSetAnimationSource(tour, toured, AnimationSource.HostPose), ctx,
            "flinch_character_set_animation_source");
        Fails(Native.CharacterSetAnimationSource(tour, toured, (AnimationSource)7), Result.ErrorInvalidArgument, ctx,
            "flinch_character_set_animation_source(7)", "flinch_character_set_animation_source");
        Transform placement;
        Ok(Native.CharacterGetPlacement(tour, toured, out placement), ctx, "flinch_character_get_placement");
        Check(Distance(placement.translation, new Vec3(0, 0, 0)) < 1e-6f && Math.Abs(placement.rotation.w) > 0.9999f,
            "a new character's placement is not the def's");
        for (int frame = 0; frame < 60; ++frame)
        {
            placement.translation.x -= 0.005f;  // the game walks it 0.3 m/s to its right
            Ok(Native.CharacterSetPlacement(tour, toured, ref placement), ctx, "flinch_character_set_placement");
            Ok(Native.CharacterSetBasePose(tour, toured, hostPose, jointCount), ctx, "flinch_character_set_base_pose");
            Ok(Native.WorldStep(tour, Dt), ctx, "flinch_world_step (tour)");
        }
        Transform[] shown = Pose(tour, toured, PoseSpace.Local, jointCount, ctx);
        for (int j = 0; j < jointCount; ++j)
        {
            Check(shown[j].rotation.x == hostPose[j].rotation.x && shown[j].rotation.y == hostPose[j].rotation.y &&
                shown[j].rotation.z == hostPose[j].rotation.z && shown[j].rotation.w == hostPose[j].rotation.w &&
                shown[j].translation.x == hostPose[j].translation.x && shown[j].translation.y == hostPose[j].translation.y &&
                shown[j].translation.z == hostPose[j].translation.z,
                "joint " + names[j] + " of the host's pose did not come back bit for bit");
        }
        Transform moved;
        Ok(Native.CharacterGetPlacement(tour, toured, out moved), ctx, "flinch_character_get_placement");
        Check(Math.Abs(moved.translation.x + 0.3f) < 1e-4f, "the placement the game set is at x " + moved.translation.x);
        var tilted = placement;
        tilted.translation.y = 0.5f;
        Fails(Native.CharacterSetPlacement(tour, toured, ref tilted), Result.ErrorInvalidArgument, ctx,
            "flinch_character_set_placement off the ground", "flinch_character_set_placement");

        // A second kind of threat: the rock's classifier, a rock the host flies and reports.
        Ok(Native.CharacterAddClassifier(tour, toured, rock), ctx, "flinch_character_add_classifier");
        Fails(Native.CharacterAddClassifier(tour, toured, rock), Result.ErrorInvalidArgument, ctx,
            "flinch_character_add_classifier of a kind it has", "rock");
        ThreatDef stoneDef = Native.DefaultThreatDef();
        stoneDef.position = new Vec3(3.0f, 1.0f, 3.0f);
        Threat stone;
        Ok(Native.ThreatSpawnHosted(tour, ref stoneDef, ThreatContact.ByHost, out stone), ctx, "flinch_threat_spawn_hosted");
        Ok(Native.ThreatSetKind(tour, stone, "rock"), ctx, "flinch_threat_set_kind");
        Ok(Native.ThreatGetKind(tour, stone, out kind), ctx, "flinch_threat_get_kind");
        Check(Native.PtrToStringUtf8(kind) == "rock", "the stone's kind is \"" + Native.PtrToStringUtf8(kind) + "\"");
        Fails(Native.ThreatSetKind(tour, stone, "no spaces"), Result.ErrorInvalidArgument, ctx,
            "flinch_threat_set_kind(\"no spaces\")", "flinch_threat_set_kind");
        Ok(Native.ThreatSetGravity(tour, stone, 0.0f), ctx, "flinch_threat_set_gravity");
        Fails(Native.ThreatSetGravity(tour, stone, float.NaN), Result.ErrorInvalidArgument, ctx,
            "flinch_threat_set_gravity(NaN)", "flinch_threat_set_gravity");
        var stoneAt = new Vec3(3.0f, 1.0f, 2.9f);
        var still = new Vec3(0.0f, 0.0f, 0.0f);
        Ok(Native.ThreatUpdate(tour, stone, ref stoneAt, ref still), ctx, "flinch_threat_update");
        Ok(Native.WorldStep(tour, Dt), ctx, "flinch_world_step (tour)");
        Ok(Native.ThreatGetState(tour, stone, out state), ctx, "flinch_threat_get_state (stone)");
        Check(state.inFlight == 1 && Distance(state.position, stoneAt) < 1e-3f,
            "the weightless stone the host holds still is not where the host put it");
        Poll(tour, ctx);
        Ok(Native.CharacterReportThreatHit(tour, toured, stone, (uint)Role.Head, ref head, ref push), ctx,
            "flinch_character_report_threat_hit");
        Ok(Native.WorldStep(tour, Dt), ctx, "flinch_world_step (tour)");
        List<Event> hits = Poll(tour, ctx);
        Check(hits.Count >= 1 && hits[0].type == EventType.HostHit && Same(hits[0].threat, stone) &&
            Same(hits[0].character, toured), "flinch_character_report_threat_hit made no HostHit naming the stone");
        CharacterState touredState;
        Ok(Native.CharacterGetState(tour, toured, out touredState), ctx, "flinch_character_get_state");
        Check(touredState == CharacterState.Responding, "a reported hit left the character " + touredState);

        // The library and classifiers cannot go while characters use them.
        Fails(Native.LibraryDestroy(ctx, library), Result.ErrorInvalidArgument, ctx,
            "flinch_library_destroy while characters use it", "flinch_library_destroy");
        Fails(Native.ClassifierDestroy(ctx, rock), Result.ErrorInvalidArgument, ctx,
            "flinch_classifier_destroy while a character uses it", "flinch_classifier_destroy");

        // ---- 4. teardown -----------------------------------------------------------------------------
        Ok(Native.ThreatDestroy(tour, stone), ctx, "flinch_threat_destroy (stone)");
        Ok(Native.CharacterDestroy(tour, toured), ctx, "flinch_character_destroy");
        Fails(Native.CharacterGetState(tour, toured, out touredState), Result.ErrorInvalidHandle, ctx,
            "flinch_character_get_state on a destroyed character", "stale (the character was destroyed)");
        Ok(Native.CharacterDestroy(world, character), ctx, "flinch_character_destroy");
        Ok(Native.WorldDestroy(tour), ctx, "flinch_world_destroy (tour)");
        Ok(Native.WorldDestroy(world), ctx, "flinch_world_destroy");
        Fails(Native.WorldStep(world, Dt), Result.ErrorInvalidHandle, ctx, "flinch_world_step on a destroyed world",
            "flinch_world_step");
        Ok(Native.WorldDestroy(reference), ctx, "flinch_world_destroy (reference)");  // with its character
        Ok(Native.ClassifierDestroy(ctx, rock), ctx, "flinch_classifier_destroy (rock)");
        Ok(Native.ClassifierDestroy(ctx, classifier), ctx, "flinch_classifier_destroy");
        Ok(Native.LibraryDestroy(ctx, library), ctx, "flinch_library_destroy");
        Fails(Native.ClassifierCheckLibrary(ctx, classifier, library), Result.ErrorInvalidHandle, ctx,
            "flinch_classifier_check_library on destroyed objects", "flinch_classifier_check_library");
        Check(Native.ContextDestroy(ctx) == Result.Ok, "flinch_context_destroy failed");
        Check(Native.ContextDestroy(ctx) == Result.ErrorInvalidHandle, "a destroyed context was destroyed again");
        Check(Native.ContextDestroy(new Context()) == Result.ErrorInvalidHandle, "the null context was destroyed");
        Check(LastError(ctx).Contains("stale"), "flinch_context_last_error of a destroyed context is \"" +
            LastError(ctx) + "\"");
        heapHandle.Free();

        Check(hookProblem_ == null, "a host hook saw a problem: " + hookProblem_);
        Check(heap.live.Count == 0, heap.live.Count + " of " + heap.allocations + " allocations were never freed");
        Check(heap.frees == heap.allocations, heap.frees + " frees for " + heap.allocations + " allocations");
        Console.WriteLine("teardown: {0} allocations through the host's hooks, all freed; {1} messages logged",
            heap.allocations, messagesLogged_);
    }
}
