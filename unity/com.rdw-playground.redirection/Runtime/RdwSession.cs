// A redirection session of RDW Playground's core as a plain C# object (no UnityEngine types):
// feed it the head pose in the room frame every frame, read the gains, the reset state and how
// to move the tracking space. The same class runs under Unity and under Mono's mono-runtime
// (crates/ffi/tests/csharp, run by cargo xtask test).
//
// The room frame: x, z in metres, the yaw counter-clockwise from +x seen from above. From
// Unity (left-handed, y up): x and z as they are, yaw = pi/2 - eulerAngles.y in radians
// (RoomFrame.YawFromUnity).
using System;
using System.Runtime.InteropServices;

namespace RdwPlayground.Redirection
{
    /// <summary>A failed call: its code (Native.Err*) and the library's one-line message.</summary>
    public class RdwException : Exception
    {
        public readonly int Code;
        public RdwException(int code, string message) : base(message + " (code " + code + ")")
        {
            Code = code;
        }
    }

    public static class RoomFrame
    {
        /// <summary>The room frame's yaw (radians) of Unity's eulerAngles.y (degrees).</summary>
        public static float YawFromUnity(float eulerY)
        {
            return (float)(Math.PI / 2 - eulerY * Math.PI / 180.0);
        }
        /// <summary>Unity's rotation about +y (degrees) of a room-frame rotation (radians):
        /// counter-clockwise seen from above is negative about Unity's +y.</summary>
        public static float UnityDegrees(float roomRadians)
        {
            return (float)(-roomRadians * 180.0 / Math.PI);
        }
    }

    public sealed class RdwSession : IDisposable
    {
        ulong handle;

        /// <summary>Options beyond the room and the controller; null fields: the defaults.</summary>
        public class Options
        {
            /// <summary>Metres; null: the room file's reset_buffer.</summary>
            public float? ResetBuffer;
            /// <summary>"steinicke-2010" or "grechkin-2016" to clamp the gains; null: none.</summary>
            public string Thresholds;
            /// <summary>The virtual path's seed; null: the scenario's.</summary>
            public ulong? Seed;
            /// <summary>The ONNX bytes' name in the controller spec and the log (rl:NAME).</summary>
            public string PolicyName;
        }

        /// <summary>A session in the room of roomToml (a room file's text; "" the paper's room)
        /// run by controller (a registered name such as "heuristic", or
        /// "translation,reset,curvature"), with an optional ONNX policy's bytes.</summary>
        public RdwSession(string roomToml, string controller, byte[] onnx = null, Options options = null)
        {
            uint v = Native.rdw_abi_version();
            if (v != Native.AbiVersion)
                throw new RdwException(Native.ErrInvalid, "the native library's ABI is " + v + ", this package's " + Native.AbiVersion);
            RdwOptions o;
            Check(Native.rdw_options_default(out o));
            var pinned = new System.Collections.Generic.List<IntPtr>();
            try
            {
                if (options != null)
                {
                    if (options.ResetBuffer.HasValue) o.ResetBuffer = options.ResetBuffer.Value;
                    if (options.Seed.HasValue) { o.Seed = options.Seed.Value; o.UseSeed = 1; }
                    o.Thresholds = Alloc(options.Thresholds, pinned);
                    o.PolicyName = Alloc(options.PolicyName, pinned);
                }
                int len = onnx == null ? 0 : onnx.Length;
                Check(Native.rdw_session_new(Native.Utf8(roomToml ?? ""), Native.Utf8(controller), onnx, (UIntPtr)len, ref o, out handle));
            }
            finally
            {
                foreach (var p in pinned) Marshal.FreeHGlobal(p);
            }
        }

        static IntPtr Alloc(string s, System.Collections.Generic.List<IntPtr> keep)
        {
            if (s == null) return IntPtr.Zero;
            var b = Native.Utf8(s);
            IntPtr p = Marshal.AllocHGlobal(b.Length);
            Marshal.Copy(b, 0, p, b.Length);
            keep.Add(p);
            return p;
        }

        static void Check(int rc)
        {
            if (rc != Native.Ok) throw new RdwException(rc, Native.LastError());
        }

        /// <summary>The native handle (0 once disposed).</summary>
        public ulong Handle { get { return handle; } }

        /// <summary>One head pose: time (s, never decreasing), position (m) and yaw (radians)
        /// in the room frame.</summary>
        public RdwFrame Update(double t, float x, float z, float yaw)
        {
            RdwFrame f;
            Check(Native.rdw_update(handle, t, x, z, yaw, out f));
            return f;
        }

        /// <summary>Re-anchors after a pause (tracking lost, a recenter).</summary>
        public void Resync(double t, float x, float z, float yaw)
        {
            Check(Native.rdw_resync(handle, t, x, z, yaw));
        }

        /// <summary>The app's next waypoint (virtual x, z); null clears it.</summary>
        public void SetTarget(float? x, float? z)
        {
            bool has = x.HasValue && z.HasValue;
            Check(Native.rdw_set_target(handle, has ? 1 : 0, has ? x.Value : 0f, has ? z.Value : 0f));
        }

        public RdwTransform WorldTransform
        {
            get { RdwTransform w; Check(Native.rdw_world_transform(handle, out w)); return w; }
        }

        public RdwCounts Counts
        {
            get { RdwCounts c; Check(Native.rdw_counts(handle, out c)); return c; }
        }

        /// <summary>Row index (0-based) of the session log.</summary>
        public RdwLogRow LogRow(ulong index)
        {
            RdwLogRow r;
            Check(Native.rdw_session_log_row(handle, index, out r));
            return r;
        }

        public void SetLogging(bool on)
        {
            Check(Native.rdw_set_logging(handle, on ? 1 : 0));
        }

        /// <summary>The session log (JSON or CSV), the file rdw replay-session checks.</summary>
        public string Log(bool json = true)
        {
            UIntPtr needed;
            int rc = Native.rdw_session_log(handle, json ? 1 : 0, null, UIntPtr.Zero, out needed);
            if (rc != Native.ErrBuffer) Check(rc);
            var buf = new byte[(int)needed];
            Check(Native.rdw_session_log(handle, json ? 1 : 0, buf, needed, out needed));
            return System.Text.Encoding.UTF8.GetString(buf, 0, buf.Length - 1);
        }

        public void Dispose()
        {
            if (handle != 0)
            {
                Native.rdw_session_free(handle);
                handle = 0;
            }
            GC.SuppressFinalize(this);
        }

        ~RdwSession()
        {
            if (handle != 0) Native.rdw_session_free(handle);
        }
    }
}
