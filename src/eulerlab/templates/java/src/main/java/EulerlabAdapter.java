// eulerlab template (Java): a program that speaks eulerlab's line protocol on stdin/stdout.
//
// It implements the sequence {{SEQ}} ({{KIND}}): {{FORMULA}}, angles in radians.
// Fill in compose and decompose in the marked region below; everything else is the protocol.
//
//   build:  mvn -q -B package
//   check:  eulerlab check exec:'java -cp target/classes EulerlabAdapter' --seq {{SEQ}}
//
// Protocol (one request line in, one response line out, flushed):
//   compose <seq> <n> a11 a12 a13 a21 ...     n rows of 3 angles
//   decompose <seq> <n> r11 r12 ... r33 ...   n rows of 9 entries, row-major
//   -> ok <n> <row> <row> ...                 a row: its numbers, or one token "!message"
// Numbers are shortest round-trip decimals, or NaN, Infinity, -Infinity.

import java.io.BufferedReader;
import java.io.IOException;
import java.io.InputStreamReader;
import java.io.PrintStream;
import java.nio.charset.StandardCharsets;

public final class EulerlabAdapter {
    private EulerlabAdapter() {}

    /**
     * Refuse a row (bad input: NaN, a reflection, ...): eulerlab counts a refusal as the right answer
     * to bad input (a ValueError) and as a failure on valid input. Any other exception is a bug: it
     * ends the program, which eulerlab reports as a crash on that row.
     */
    static IllegalArgumentException refuse(String message) {
        return new IllegalArgumentException(message);
    }

    // ==== eulerlab: your implementation below ====
    // compose: 3 angles of {{SEQ}} in argument order (radians) -> R, 9 entries row-major (r[3 * i + j] = R_ij).
    // decompose: R, 9 entries row-major -> 3 angles (canonical box: {{RANGES}}).
    static double[] compose(double[] a) {
        throw refuse("not implemented");
    }

    static double[] decompose(double[] r) {
        throw refuse("not implemented");
    }
    // ==== eulerlab: end of your implementation ====

    static final String SEQ = "{{SEQ}}";

    static void putNumber(StringBuilder out, double x) {
        // Double.toString reads back as x; it writes NaN, Infinity and -Infinity as the protocol does.
        out.append(Double.toString(x));
    }

    static void putRefusal(StringBuilder out, String message) {
        String text = message == null || message.isEmpty() ? "refused" : message.replaceAll("\\s", "_");
        out.append('!').append(text);
    }

    /** The response to one request line ("error ..." for a malformed request). */
    static String answer(String line) {
        String[] toks = line.trim().split("\\s+");
        if (toks.length < 3 || !(toks[0].equals("compose") || toks[0].equals("decompose"))) {
            return "error expected 'compose|decompose <seq> <n> values...'";
        }
        boolean isCompose = toks[0].equals("compose");
        String seq = toks[1];
        int width = isCompose ? seq.length() : 9;
        long n;
        try {
            n = Long.parseLong(toks[2]);
        } catch (NumberFormatException e) {
            n = -1;
        }
        if (n < 0 || toks.length != 3 + n * width) {
            return "error expected <n> and then n rows of " + width + " numbers";
        }
        StringBuilder out = new StringBuilder(24 * toks.length + 16).append("ok ").append(n);
        for (int row = 0; row < n; row++) {
            out.append(' ');
            double[] values = new double[width];
            boolean parsed = true;
            for (int k = 0; k < width; k++) {
                try {
                    values[k] = Double.parseDouble(toks[3 + row * width + k]); // reads NaN, Infinity too
                } catch (NumberFormatException e) {
                    parsed = false;
                }
            }
            if (!parsed) {
                putRefusal(out, "unreadable number");
                continue;
            }
            if (!seq.equals(SEQ)) {
                putRefusal(out, "this program implements " + SEQ + ", not " + seq);
                continue;
            }
            try {
                double[] result = isCompose ? compose(values) : decompose(values);
                for (int k = 0; k < result.length; k++) {
                    if (k > 0) {
                        out.append(' ');
                    }
                    putNumber(out, result[k]);
                }
            } catch (IllegalArgumentException e) {
                putRefusal(out, e.getMessage());
            }
        }
        return out.toString();
    }

    public static void main(String[] args) throws IOException {
        BufferedReader in = new BufferedReader(new InputStreamReader(System.in, StandardCharsets.UTF_8), 1 << 20);
        PrintStream out = new PrintStream(System.out, false, StandardCharsets.UTF_8);
        out.println("hello eulerlab-protocol 1 name=eulerlab-java-template version=0.1.0 conventions=" + SEQ
                + " ops=compose,decompose degrees=0 batch=0");
        out.flush();
        String line;
        while ((line = in.readLine()) != null) {
            if (line.isBlank()) {
                continue;
            }
            out.println(answer(line));
            out.flush(); // eulerlab waits for each line
        }
    }
}
