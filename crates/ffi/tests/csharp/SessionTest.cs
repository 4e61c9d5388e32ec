// The Unity package's plain C# (Native.cs, RdwSession.cs) under Mono against the cdylib:
// drives an RdwSession with a head track and writes its log, which cargo xtask test compares
// with the C example's log byte for byte and replays through the native core; then the
// hostile calls a C# caller can make, each an RdwException with its code.
//
//   mcs -out:SessionTest.exe Native.cs RdwSession.cs SessionTest.cs
//   LD_LIBRARY_PATH=$TARGET/release mono SessionTest.exe TRACK.csv LOG.json [ROOM.toml]
using System;
using System.Globalization;
using System.IO;
using RdwPlayground.Redirection;

static class SessionTest
{
    static int failures = 0;

    static void Expect(int code, Action call, string what)
    {
        try
        {
            call();
            Console.Error.WriteLine("SessionTest: " + what + ": no error, expected code " + code);
            failures++;
        }
        catch (RdwException e)
        {
            if (e.Code != code)
            {
                Console.Error.WriteLine("SessionTest: " + what + ": " + e.Message + ", expected code " + code);
                failures++;
            }
        }
    }

    static int Main(string[] args)
    {
        if (args.Length < 2)
        {
            Console.Error.WriteLine("usage: SessionTest.exe TRACK.csv LOG.json [ROOM.toml]");
            return 2;
        }
        var lines = File.ReadAllLines(args[0]);
        if (lines.Length == 0 || !lines[0].StartsWith("t,x,z,yaw"))
        {
            Console.Error.WriteLine(args[0] + ": expected the header t,x,z,yaw");
            return 2;
        }
        long resets = 0;
        // The room the track was walked in (walk.c takes the same file); none: the paper's room.
        string room = args.Length > 2 ? File.ReadAllText(args[2]) : "";
        using (var s = new RdwSession(room, "heuristic"))
        {
            RdwFrame f = default(RdwFrame);
            var inv = CultureInfo.InvariantCulture;
            for (int i = 1; i < lines.Length; i++)
            {
                var c = lines[i].Split(',');
                if (c.Length != 4) continue;
                // "R" round-trip decimals read back to the same bits: double for t, float for the rest.
                f = s.Update(double.Parse(c[0], inv), float.Parse(c[1], inv), float.Parse(c[2], inv), float.Parse(c[3], inv));
                if (f.Reset == Native.ResetDue) resets++;
            }
            var counts = s.Counts;
            if ((long)counts.Resets != resets || (long)counts.LogRows != lines.Length - 1)
            {
                Console.Error.WriteLine("SessionTest: counts " + counts.Resets + " resets, " + counts.LogRows + " rows; frames said " + resets);
                failures++;
            }
            var w = s.WorldTransform;
            if (w.Rotation != f.World.Rotation || w.X != f.World.X || w.Z != f.World.Z)
            {
                Console.Error.WriteLine("SessionTest: the transform read back differs from the last frame's");
                failures++;
            }
            var row = s.LogRow(counts.LogRows - 1);
            if (row.HasFrame != 1 || row.T != f.T || row.CurvatureGain != f.CurvatureGain || row.World.X != f.World.X)
            {
                Console.Error.WriteLine("SessionTest: the last log row differs from the last frame");
                failures++;
            }
            Expect(Native.ErrInvalid, () => s.LogRow(counts.LogRows), "a log row past the end");
            File.WriteAllText(args[1], s.Log(true));
            Console.WriteLine("SessionTest: " + (lines.Length - 1) + " poses, " + counts.Resets + " resets, "
                + counts.PhysicalM.ToString("F2", inv) + " m physical, " + counts.VirtualM.ToString("F2", inv) + " m virtual; log " + args[1]);
        }

        // Hostile calls: each a code, never a crash.
        Expect(Native.ErrRoom, () => new RdwSession("[room\nwidth = ", "heuristic"), "a malformed room file");
        Expect(Native.ErrController, () => new RdwSession("", "no-such"), "an unknown controller");
        Expect(Native.ErrPolicy, () => new RdwSession("", null, new byte[] { 1, 2, 3 }), "junk ONNX bytes");
        Expect(Native.ErrInvalid, () => new RdwSession("", "heuristic", null, new RdwSession.Options { Thresholds = "nobody" }), "an unknown threshold set");
        var t = new RdwSession("", "heuristic", null, new RdwSession.Options { Thresholds = "steinicke-2010", ResetBuffer = 0.4f, Seed = 3 });
        t.Update(0.0, 0f, 0f, 1.5f);
        Expect(Native.ErrInvalid, () => t.Update(0.1, float.NaN, 0f, 1.5f), "a NaN position");
        Expect(Native.ErrInvalid, () => t.Update(1e6, 0f, 0f, 1.5f), "a huge time jump");
        t.Resync(1e6, 0f, 0f, 1.5f);
        t.Update(1e6 + 0.1, 0f, 0.1f, 1.5f);
        ulong old = t.Handle;
        t.Dispose();
        RdwFrame g;
        int rc = Native.rdw_update(old, 1e6 + 0.2, 0f, 0f, 1.5f, out g);
        if (rc != Native.ErrHandle)
        {
            Console.Error.WriteLine("SessionTest: a freed session gave " + rc);
            failures++;
        }
        Expect(Native.ErrHandle, () => t.Update(1e6 + 0.3, 0f, 0f, 1.5f), "a disposed session");
        if (failures > 0)
        {
            Console.Error.WriteLine("SessionTest: " + failures + " failed checks");
            return 1;
        }
        return 0;
    }
}
