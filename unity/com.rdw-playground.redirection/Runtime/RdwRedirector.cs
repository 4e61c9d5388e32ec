// Each frame: reads the head (its pose inside the tracking space is the physical pose), calls
// the session, and moves the tracking space in the world about the head, as the Redirected
// Walking Toolkit's RedirectionManager (InjectRotation: RotateAround the head; InjectTranslation:
// Translate in world space) and OpenRDW's Resetter.InjectRotation do; shows a reset prompt
// while a reset asks the person to turn. Needs UnityEngine: it was NOT compiled here (no Unity
// editor on the machine); Native.cs and RdwSession.cs were, with Mono (cargo xtask test).
using UnityEngine;

namespace RdwPlayground.Redirection
{
    public class RdwRedirector : MonoBehaviour
    {
        [Tooltip("The tracking space (XR Origin): the head's parent that the redirection moves.")]
        public Transform trackingSpace;
        [Tooltip("The head (the main camera under the tracking space).")]
        public Transform head;
        [Tooltip("The room file (TOML, as 'export room file' on the page writes it); empty: the paper's 15 m room.")]
        public TextAsset roomFile;
        [Tooltip("A controller name (heuristic, arc, messinger-apf, ...) or 'translation,reset,curvature'; empty with a policy: the policy decides.")]
        public string controller = "heuristic";
        [Tooltip("An ONNX policy from the page's 'train for this room' or models/ (rename to .bytes so Unity imports it).")]
        public TextAsset policy;
        [Tooltip("A perceptual threshold set to clamp the gains into: steinicke-2010, grechkin-2016, or empty.")]
        public string thresholds = "";
        [Tooltip("Shown while a reset asks the person to turn; its text says which way.")]
        public GameObject resetPrompt;
        public UnityEngine.UI.Text resetText;
        [Tooltip("After the delta, set the tracking space from the core's absolute transform: summed in floats, the deltas drift (more than 1e-4 rad in a minute in the crate's test).")]
        public bool correctDrift = true;

        RdwSession session;
        // The tracking space's own yaw in the world at the start: the core's virtual frame
        // is the world turned by it (and shifted, which a pivot at the head absorbs).
        Quaternion origin;
        Vector3 originPosition;
        public RdwFrame LastFrame { get; private set; }

        void Start()
        {
            var options = new RdwSession.Options
            {
                Thresholds = string.IsNullOrEmpty(thresholds) ? null : thresholds,
                PolicyName = policy != null ? policy.name + ".onnx" : null,
            };
            session = new RdwSession(roomFile != null ? roomFile.text : "", controller,
                policy != null ? policy.bytes : null, options);
            origin = Quaternion.Euler(0f, trackingSpace.eulerAngles.y, 0f);
            originPosition = trackingSpace.position;
            if (resetPrompt != null) resetPrompt.SetActive(false);
        }

        void LateUpdate()
        {
            // The physical pose: the head inside the tracking space, in the room frame.
            Vector3 p = head.localPosition;
            float yaw = RoomFrame.YawFromUnity(head.localEulerAngles.y);
            RdwFrame f;
            try
            {
                f = session.Update(Time.timeAsDouble, p.x, p.z, yaw);
            }
            catch (RdwException e)
            {
                if (e.Code != Native.ErrInvalid) throw;
                // A pause (a gap over 5 s, tracking lost): re-anchor and go on.
                session.Resync(Time.timeAsDouble, p.x, p.z, yaw);
                return;
            }
            LastFrame = f;
            // Rotate about the head (where the core's pivot, the head seen before this change,
            // is in the world), then translate: the core's change of the world transform (room
            // radians counter-clockwise = negative degrees about Unity's +y).
            trackingSpace.RotateAround(head.position, Vector3.up, RoomFrame.UnityDegrees(f.DeltaRotation));
            trackingSpace.Translate(origin * new Vector3(f.DeltaX, 0f, f.DeltaZ), Space.World);
            if (correctDrift)
            {
                // The same pose from the absolute transform: virtual = R(rotation) p + (x, z).
                trackingSpace.SetPositionAndRotation(
                    originPosition + origin * new Vector3(f.World.X, 0f, f.World.Z),
                    origin * Quaternion.Euler(0f, RoomFrame.UnityDegrees(f.World.Rotation), 0f));
            }
            ShowPrompt(f);
        }

        void ShowPrompt(RdwFrame f)
        {
            if (resetPrompt == null) return;
            bool on = f.Reset == Native.ResetDue || f.Reset == Native.ResetTurning;
            resetPrompt.SetActive(on);
            if (on && resetText != null)
            {
                float deg = f.ResetTurn * Mathf.Rad2Deg;
                resetText.text = string.Format("Turn {0} {1:0} degrees", deg > 0 ? "left" : "right", Mathf.Abs(deg));
            }
        }

        void OnDestroy()
        {
            if (session != null) session.Dispose();
        }
    }
}
