// P/Invoke declarations of RDW Playground's C ABI (crates/ffi/include/rdw.h, ABI version 1).
// Plain C#: no UnityEngine types, so Mono's mcs compiles it outside Unity (cargo xtask test).
// Strings go in as NUL-terminated UTF-8 bytes (the header's const char *), never as
// marshalled strings, whose encoding differs between platforms.
using System;
using System.Runtime.InteropServices;

namespace RdwPlayground.Redirection
{
    /// <summary>The layout of rdw.h's RdwTransform.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct RdwTransform
    {
        public float Rotation; // radians, counter-clockwise seen from above
        public float X;
        public float Z;
    }

    /// <summary>The layout of rdw.h's RdwFrame.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct RdwFrame
    {
        public double T;
        public int Decision; // Native.DecisionNone ..
        public int Reset; // Native.ResetNone ..
        public float TranslationGain;
        public float CurvatureGain;
        public float RotationGain;
        public float ResetTarget; // NaN when no reset
        public float ResetTurn; // NaN when no reset
        public float DeltaRotation;
        public float DeltaPivotX;
        public float DeltaPivotZ;
        public float DeltaX;
        public float DeltaZ;
        public RdwTransform World;
        public float VirtX;
        public float VirtZ;
        public float VirtHeading;
    }

    /// <summary>The layout of rdw.h's RdwCounts.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct RdwCounts
    {
        public ulong Resets;
        public ulong ResetsWall;
        public ulong ResetsObstacle;
        public ulong ResetsInside;
        public ulong Fallbacks;
        public ulong Walks;
        public ulong TurnTicks;
        public double PhysicalM;
        public double VirtualM;
        public ulong LogRows;
    }

    /// <summary>The layout of rdw.h's RdwLogRow: a log row's input and what the update did.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct RdwLogRow
    {
        public int Event; // Native.LogUpdate ..
        public int HasFrame;
        public double T;
        public float X;
        public float Z;
        public float Yaw;
        public int Decision;
        public int Reset;
        public float TranslationGain;
        public float CurvatureGain;
        public float RotationGain;
        public float ResetTarget;
        public float ResetTurn;
        public RdwTransform World;
        public float VirtX;
        public float VirtZ;
        public float VirtHeading;
    }

    /// <summary>The layout of rdw.h's RdwOptions (the pointers are UTF-8 strings or zero).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct RdwOptions
    {
        public float ResetBuffer;
        public IntPtr Thresholds;
        public ulong Seed;
        public int UseSeed;
        public IntPtr PolicyName;
    }

    public static class Native
    {
        // librdw_ffi.so / rdw_ffi.dll / librdw_ffi.dylib; iOS links it statically ("__Internal").
#if UNITY_IOS && !UNITY_EDITOR
        const string Lib = "__Internal";
#else
        const string Lib = "rdw_ffi";
#endif
        public const uint AbiVersion = 1;

        public const int Ok = 0;
        public const int ErrNull = 1;
        public const int ErrHandle = 2;
        public const int ErrBusy = 3;
        public const int ErrInvalid = 4;
        public const int ErrRoom = 5;
        public const int ErrController = 6;
        public const int ErrPolicy = 7;
        public const int ErrBuffer = 8;
        public const int ErrControllerFailed = 9;
        public const int ErrPanic = 10;

        public const int ResetNone = 0;
        public const int ResetDue = 1;
        public const int ResetTurning = 2;
        public const int ResetDone = 3;

        public const int LogUpdate = 0;
        public const int LogResync = 1;
        public const int LogTarget = 2;

        public const int DecisionNone = 0;
        public const int DecisionWalk = 1;
        public const int DecisionTurn = 2;
        public const int DecisionReset = 3;

        [DllImport(Lib)] public static extern uint rdw_abi_version();
        [DllImport(Lib)] public static extern IntPtr rdw_last_error_message();
        [DllImport(Lib)] public static extern int rdw_options_default(out RdwOptions options);
        [DllImport(Lib)] public static extern int rdw_session_new(byte[] roomToml, byte[] controller, byte[] onnx, UIntPtr onnxLen, ref RdwOptions options, out ulong session);
        [DllImport(Lib)] public static extern int rdw_session_free(ulong session);
        [DllImport(Lib)] public static extern int rdw_update(ulong session, double t, float x, float z, float yaw, out RdwFrame frame);
        [DllImport(Lib)] public static extern int rdw_resync(ulong session, double t, float x, float z, float yaw);
        [DllImport(Lib)] public static extern int rdw_set_target(ulong session, int hasTarget, float x, float z);
        [DllImport(Lib)] public static extern int rdw_world_transform(ulong session, out RdwTransform transform);
        [DllImport(Lib)] public static extern int rdw_counts(ulong session, out RdwCounts counts);
        [DllImport(Lib)] public static extern int rdw_session_log_row(ulong session, ulong index, out RdwLogRow row);
        [DllImport(Lib)] public static extern int rdw_set_logging(ulong session, int on);
        [DllImport(Lib)] public static extern int rdw_session_log(ulong session, int json, [In, Out] byte[] buf, UIntPtr cap, out UIntPtr needed);

        /// <summary>A NUL-terminated UTF-8 copy of s (null stays null).</summary>
        public static byte[] Utf8(string s)
        {
            if (s == null) return null;
            var b = System.Text.Encoding.UTF8.GetBytes(s);
            Array.Resize(ref b, b.Length + 1);
            return b;
        }

        /// <summary>A NUL-terminated UTF-8 string at p.</summary>
        public static string FromUtf8(IntPtr p)
        {
            if (p == IntPtr.Zero) return "";
            int n = 0;
            while (Marshal.ReadByte(p, n) != 0) n++;
            var b = new byte[n];
            Marshal.Copy(p, b, 0, n);
            return System.Text.Encoding.UTF8.GetString(b);
        }

        /// <summary>This thread's last error message.</summary>
        public static string LastError()
        {
            return FromUtf8(rdw_last_error_message());
        }
    }
}
