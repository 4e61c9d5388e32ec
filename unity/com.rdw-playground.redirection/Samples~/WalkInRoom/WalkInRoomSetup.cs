// Sample: put this on the XR Origin (the tracking space) of a scene; it adds an RdwRedirector
// with the heuristic in the room file given (or the paper's 15 m room) and a world-space text
// as the reset prompt in front of the head. Not compiled here (no Unity editor).
using RdwPlayground.Redirection;
using UnityEngine;
using UnityEngine.UI;

public class WalkInRoomSetup : MonoBehaviour
{
    public TextAsset roomFile;
    public string controller = "heuristic";

    void Awake()
    {
        var head = Camera.main.transform;
        var canvas = new GameObject("Reset prompt", typeof(Canvas));
        canvas.GetComponent<Canvas>().renderMode = RenderMode.WorldSpace;
        canvas.transform.SetParent(head, false);
        canvas.transform.localPosition = new Vector3(0f, 0f, 1.5f);
        canvas.transform.localScale = Vector3.one * 0.002f;
        var text = new GameObject("Text", typeof(Text)).GetComponent<Text>();
        text.transform.SetParent(canvas.transform, false);
        text.font = Resources.GetBuiltinResource<Font>("LegacyRuntime.ttf");
        text.fontSize = 48;
        text.alignment = TextAnchor.MiddleCenter;
        text.rectTransform.sizeDelta = new Vector2(800, 200);

        var r = gameObject.AddComponent<RdwRedirector>();
        r.trackingSpace = transform;
        r.head = head;
        r.roomFile = roomFile;
        r.controller = controller;
        r.resetPrompt = canvas;
        r.resetText = text;
    }
}
